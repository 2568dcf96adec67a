# Semantic regions of a mapped session (spcomapgan map-session / spcomapgan export).
# frame: the map frame of the session's ROS map (map_server conventions: origin = pose of the
#   lower-left corner of the lower-left pixel); all coordinates are metres in that frame.
# classes: the checkpoint's classes; zone_value = the value of the class in zone_mask.png.
# regions: one per connected area of one class (ids as in regions.csv and semantic_map.npz),
#   largest first. polygons: one per 8-connected piece of the region, largest first; outer ring
#   counter-clockwise, holes clockwise, [x, y] metres, last vertex not repeated. Every cell of
#   the region lies inside its polygons (outside their holes).
#   area_m2 / centroid: of the region's cells; polygon_area_m2: of the (simplified) polygons.
#   words: the most probable words of the region, p(word | region).
format: spcomapgan/semantic_regions
format_version: 1
frame:
  frame_id: map
  map: /work/shared/data/spcomapping_sigverse/map/room1dk5.yaml
  image: zone_mask.png
  width: 384
  height: 384
  resolution: 0.05
  origin: [-10.0, -10.0, 0.0]
method: spcomapgan
simplify_tolerance_m: 0.05
zone_none: 0
classes:
- index: 0
  class: living_room
  zone_value: 1
  place_words: [living, living_room, lounge, sofa_room]
  area_m2: 12.0025
- index: 1
  class: kitchen
  zone_value: 2
  place_words: [kitchen, dining, dining_room]
  area_m2: 10.105
- index: 2
  class: bedroom
  zone_value: 3
  place_words: [bedroom, bed_room]
  area_m2: 11.0575
- index: 3
  class: bathroom
  zone_value: 4
  place_words: [shower, bath, bathroom, shower_room]
  area_m2: 1.605
- index: 4
  class: toilet
  zone_value: 5
  place_words: [toilet, restroom, lavatory, wc]
  area_m2: 4.31
- index: 5
  class: washroom
  zone_value: 6
  place_words: [washroom, washing_room, dressing_room]
  area_m2: 2.9575
- index: 6
  class: closet
  zone_value: 7
  place_words: [closet, wardrobe, storage]
  area_m2: 0.0
- index: 7
  class: balcony
  zone_value: 8
  place_words: [balcony, veranda]
  area_m2: 0.0625
- index: 8
  class: corridor
  zone_value: 9
  place_words: [corridor, hall, hallway]
  area_m2: 0.0
- index: 9
  class: entrance
  zone_value: 10
  place_words: [entrance, genkan, entryway]
  area_m2: 4.455
regions:
- id: 1
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 11.8075
  cells: 4723
  centroid: [-2.8214, -2.5834]
  words: [{word: living, p: 0.485985}, {word: chair, p: 0.200599}, {word: table, p: 0.106738}, {word: entrance, p: 0.032279}, {word: kitchen, p: 0.026701}]
  polygon_area_m2: 11.8075
  polygons:
  - outer: [[-5.6, -3.35], [-5.6, -3.8], [-5.35, -3.8], [-5.35, -4.05], [-0.9, -4.05], [-0.9, -1.25], [-1.45, -1.25], [-1.45, -1.1], [-1.3, -1.1], [-1.3, -0.95], [-1.45, -0.95], [-1.45, -0.8], [-1.3, -0.8], [-1.3, -0.65], [-1.75, -0.65], [-1.75, -0.8], [-2.2, -0.8], [-2.2, -0.95], [-2.95, -0.95], [-2.95, -0.8], [-3.1, -0.8], [-3.1, -0.65], [-3.4, -0.65], [-3.4, -0.5], [-3.55, -0.5], [-3.55, -0.35], [-3.85, -0.35], [-3.85, -0.8], [-3.55, -0.8], [-3.55, -1.25], [-3.85, -1.25], [-3.85, -1.55], [-4.0, -1.55], [-4.0, -1.7], [-4.15, -1.7], [-4.15, -1.85], [-4.3, -1.85], [-4.3, -2.0], [-4.45, -2.0], [-4.45, -2.3], [-4.6, -2.3], [-4.6, -2.45], [-4.75, -2.45], [-4.75, -3.2], [-4.9, -3.2], [-4.9, -3.35], [-5.05, -3.35], [-5.05, -3.5], [-5.2, -3.5], [-5.2, -3.35]]
    holes: []
- id: 2
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 10.27
  cells: 4108
  centroid: [0.1015, -0.9359]
  words: [{word: bedroom, p: 0.367598}, {word: shelf, p: 0.278617}, {word: wall, p: 0.101938}, {word: bed, p: 0.100654}, {word: living, p: 0.022761}]
  polygon_area_m2: 10.3225
  polygons:
  - outer: [[-1.15, 1.15], [-1.15, 0.85], [-1.45, 0.85], [-1.45, -0.05], [-1.3, -0.05], [-1.3, -0.35], [-1.15, -0.35], [-1.15, -1.25], [-0.9, -1.25], [-0.9, -0.45], [-0.75, -0.45], [-0.75, -3.35], [1.25, -3.35], [1.25, 1.2], [-0.95, 1.25], [-1.0, 1.15]]
    holes: []
- id: 3
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 9.115
  cells: 3646
  centroid: [-3.282, 0.6131]
  words: [{word: kitchen, p: 0.467451}, {word: refrigerator, p: 0.179777}, {word: living, p: 0.159785}, {word: wall, p: 0.066799}, {word: chair, p: 0.021881}]
  polygon_area_m2: 9.1387
  polygons:
  - outer: [[-1.15, -0.8], [-1.15, -0.35], [-1.3, -0.35], [-1.3, -0.05], [-1.45, -0.05], [-1.45, 0.85], [-1.6, 0.85], [-1.6, 1.0], [-1.75, 1.0], [-1.75, 1.45], [-1.9, 1.45], [-1.9, 1.6], [-2.05, 1.6], [-2.05, 2.35], [-2.35, 2.35], [-2.35, 2.65], [-2.75, 2.65], [-2.8, 1.6], [-5.6, 1.6], [-5.6, -0.05], [-4.0, -0.05], [-4.0, -0.35], [-3.55, -0.35], [-3.55, -0.5], [-3.4, -0.5], [-3.4, -0.65], [-3.1, -0.65], [-3.1, -0.8], [-2.95, -0.8], [-2.95, -0.95], [-2.2, -0.95], [-2.2, -0.8], [-1.75, -0.8], [-1.75, -0.65], [-1.3, -0.65], [-1.3, -0.8]]
    holes: []
- id: 4
  class: entrance
  class_index: 9
  zone_value: 10
  place_name: entrance
  area_m2: 4.455
  cells: 1782
  centroid: [-4.8384, -1.4833]
  words: [{word: entrance, p: 0.582104}, {word: tv, p: 0.174038}, {word: living, p: 0.069246}, {word: chair, p: 0.033431}, {word: table, p: 0.022122}]
  polygon_area_m2: 4.455
  polygons:
  - outer: [[-4.45, -0.05], [-5.2, -0.05], [-5.2, -0.2], [-5.6, -0.2], [-5.6, -3.35], [-5.2, -3.35], [-5.2, -3.5], [-5.05, -3.5], [-5.05, -3.35], [-4.9, -3.35], [-4.9, -3.2], [-4.75, -3.2], [-4.75, -2.45], [-4.6, -2.45], [-4.6, -2.3], [-4.45, -2.3], [-4.45, -2.0], [-4.3, -2.0], [-4.3, -1.85], [-4.15, -1.85], [-4.15, -1.7], [-4.0, -1.7], [-4.0, -1.55], [-3.85, -1.55], [-3.85, -1.25], [-3.55, -1.25], [-3.55, -0.8], [-3.85, -0.8], [-3.85, -0.35], [-4.15, -0.35], [-4.15, -0.2], [-4.45, -0.2]]
    holes:
    - [[-5.05, -3.05], [-4.9, -3.05], [-4.9, -3.2], [-5.05, -3.2]]
- id: 5
  class: toilet
  class_index: 4
  zone_value: 5
  place_name: toilet
  area_m2: 4.31
  cells: 1724
  centroid: [-1.2652, 4.0395]
  words: [{word: toilet, p: 0.300628}, {word: shower, p: 0.236888}, {word: wall, p: 0.098444}, {word: living, p: 0.041587}, {word: washroom, p: 0.037604}]
  polygon_area_m2: 4.31
  polygons:
  - outer: [[-2.75, 4.8], [-2.75, 3.55], [-2.35, 3.55], [-2.35, 3.25], [-2.5, 3.25], [-2.5, 2.95], [-2.35, 2.95], [-2.35, 2.8], [-2.2, 2.8], [-2.2, 2.95], [-2.05, 2.95], [-2.05, 3.1], [-1.75, 3.1], [-1.75, 3.25], [-0.55, 3.25], [-0.55, 3.4], [-0.7, 3.4], [-0.7, 3.55], [-0.25, 3.55], [-0.25, 3.85], [0.35, 3.85], [0.35, 4.15], [0.65, 4.15], [0.65, 4.8], [-0.85, 4.8], [-0.85, 4.45], [-1.0, 4.45], [-1.0, 4.3], [-1.45, 4.3], [-1.45, 4.8]]
    holes:
    - [[0.05, 4.15], [0.2, 4.15], [0.2, 4.0], [0.05, 4.0]]
- id: 6
  class: washroom
  class_index: 5
  zone_value: 6
  place_name: washroom
  area_m2: 2.6425
  cells: 1057
  centroid: [-1.453, 2.1311]
  words: [{word: washroom, p: 0.309257}, {word: living, p: 0.181694}, {word: shower, p: 0.169764}, {word: kitchen, p: 0.111986}, {word: bedroom, p: 0.032744}]
  polygon_area_m2: 2.6475
  polygons:
  - outer: [[-1.75, 3.25], [-1.75, 3.1], [-2.05, 3.1], [-2.05, 2.95], [-2.2, 2.95], [-2.2, 2.8], [-2.35, 2.8], [-2.35, 2.35], [-2.05, 2.35], [-2.05, 1.6], [-1.9, 1.6], [-1.9, 1.45], [-1.75, 1.45], [-1.75, 1.0], [-1.6, 1.0], [-1.6, 0.85], [-1.15, 0.85], [-1.15, 1.15], [-1.0, 1.15], [-0.9, 1.25], [-0.9, 1.7], [-0.7, 1.75], [-0.7, 1.9], [-0.55, 1.9], [-0.55, 2.05], [-0.7, 2.05], [-0.7, 2.2], [-0.55, 2.2], [-0.55, 2.35], [-0.85, 2.35], [-0.85, 2.95], [-1.15, 2.95], [-1.15, 3.1], [-1.45, 3.1], [-1.45, 3.25]]
    holes: []
- id: 7
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 0.9675
  cells: 387
  centroid: [0.0936, 2.1529]
  words: [{word: living, p: 0.213641}, {word: kitchen, p: 0.212147}, {word: washroom, p: 0.109105}, {word: refrigerator, p: 0.079625}, {word: shower, p: 0.0643}]
  polygon_area_m2: 0.9675
  polygons:
  - outer: [[0.65, 2.65], [0.5, 2.65], [0.5, 2.8], [0.35, 2.8], [0.35, 2.65], [0.05, 2.65], [0.05, 2.35], [-0.1, 2.35], [-0.1, 2.5], [-0.25, 2.5], [-0.25, 2.35], [-0.55, 2.35], [-0.55, 1.9], [-0.7, 1.9], [-0.7, 1.75], [0.65, 1.75]]
    holes: []
- id: 8
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: shower
  area_m2: 0.81
  cells: 324
  centroid: [0.1583, 3.55]
  words: [{word: toilet, p: 0.132473}, {word: shower, p: 0.126335}, {word: bedroom, p: 0.087418}, {word: entrance, p: 0.081099}, {word: living, p: 0.078556}]
  polygon_area_m2: 0.81
  polygons:
  - outer: [[0.65, 4.15], [0.35, 4.15], [0.35, 3.85], [-0.25, 3.85], [-0.25, 3.55], [-0.7, 3.55], [-0.7, 3.4], [-0.55, 3.4], [-0.55, 3.25], [0.05, 3.25], [0.05, 3.1], [0.2, 3.1], [0.2, 3.25], [0.35, 3.25], [0.35, 3.1], [0.65, 3.1]]
    holes: []
- id: 9
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 0.7425
  cells: 297
  centroid: [-0.4523, 2.8432]
  words: [{word: bedroom, p: 0.193152}, {word: shelf, p: 0.148612}, {word: living, p: 0.12129}, {word: washroom, p: 0.108381}, {word: shower, p: 0.070795}]
  polygon_area_m2: 0.7425
  polygons:
  - outer: [[-0.85, 3.25], [-0.85, 3.1], [-1.0, 3.1], [-1.0, 2.95], [-0.85, 2.95], [-0.85, 2.35], [-0.25, 2.35], [-0.25, 2.65], [0.05, 2.65], [0.05, 3.25]]
    holes: []
- id: 10
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: shower
  area_m2: 0.315
  cells: 126
  centroid: [-2.5679, 3.1]
  words: [{word: toilet, p: 0.193342}, {word: shower, p: 0.167924}, {word: living, p: 0.083791}, {word: wall, p: 0.080593}, {word: kitchen, p: 0.069434}]
  polygon_area_m2: 0.315
  polygons:
  - outer: [[-2.75, 3.55], [-2.75, 2.65], [-2.35, 2.65], [-2.35, 2.95], [-2.5, 2.95], [-2.5, 3.25], [-2.35, 3.25], [-2.35, 3.55]]
    holes: []
- id: 11
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: shower
  area_m2: 0.2775
  cells: 111
  centroid: [-1.1682, 4.5642]
  words: [{word: toilet, p: 0.23496}, {word: shower, p: 0.187629}, {word: wall, p: 0.091586}, {word: living, p: 0.046033}, {word: washroom, p: 0.044598}]
  polygon_area_m2: 0.2775
  polygons:
  - outer: [[-1.45, 4.8], [-1.45, 4.3], [-1.0, 4.3], [-1.0, 4.45], [-0.85, 4.45], [-0.85, 4.8]]
    holes: []
- id: 12
  class: washroom
  class_index: 5
  zone_value: 6
  place_name: washroom
  area_m2: 0.225
  cells: 90
  centroid: [0.35, 2.875]
  words: [{word: living, p: 0.161555}, {word: kitchen, p: 0.143725}, {word: washroom, p: 0.114241}, {word: bedroom, p: 0.089569}, {word: shower, p: 0.074801}]
  polygon_area_m2: 0.225
  polygons:
  - outer: [[0.05, 3.1], [0.05, 2.65], [0.35, 2.65], [0.35, 2.8], [0.5, 2.8], [0.5, 2.65], [0.65, 2.65], [0.65, 3.1], [0.35, 3.1], [0.35, 2.95], [0.2, 2.95], [0.2, 3.1]]
    holes: []
- id: 13
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: shower
  area_m2: 0.1125
  cells: 45
  centroid: [-1.135, 3.145]
  words: [{word: shower, p: 0.13582}, {word: washroom, p: 0.131464}, {word: living, p: 0.119543}, {word: toilet, p: 0.103965}, {word: bedroom, p: 0.079939}]
  polygon_area_m2: 0.1125
  polygons:
  - outer: [[-1.45, 3.25], [-1.45, 3.1], [-1.15, 3.1], [-1.15, 2.95], [-1.0, 2.95], [-1.0, 3.1], [-0.85, 3.1], [-0.85, 3.25]]
    holes: []
- id: 14
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.09
  cells: 36
  centroid: [-4.1875, -0.1625]
  words: [{word: living, p: 0.281547}, {word: kitchen, p: 0.178207}, {word: entrance, p: 0.163289}, {word: chair, p: 0.101237}, {word: refrigerator, p: 0.072608}]
  polygon_area_m2: 0.09
  polygons:
  - outer: [[-4.45, -0.05], [-4.45, -0.2], [-4.15, -0.2], [-4.15, -0.35], [-4.0, -0.35], [-4.0, -0.05]]
    holes: []
- id: 15
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: shower
  area_m2: 0.0675
  cells: 27
  centroid: [-1.275, -1.125]
  words: [{word: living, p: 0.171023}, {word: kitchen, p: 0.106679}, {word: toilet, p: 0.090631}, {word: bedroom, p: 0.082887}, {word: chair, p: 0.077766}]
  polygon_area_m2: 0.0675
  polygons:
  - outer: [[-1.15, -0.95], [-1.3, -0.95], [-1.3, -1.1], [-1.45, -1.1], [-1.45, -1.25], [-1.15, -1.25]]
    holes: []
- id: 16
  class: washroom
  class_index: 5
  zone_value: 6
  place_name: washroom
  area_m2: 0.0675
  cells: 27
  centroid: [-0.075, 2.525]
  words: [{word: living, p: 0.203365}, {word: kitchen, p: 0.169088}, {word: washroom, p: 0.115478}, {word: bedroom, p: 0.097619}, {word: shelf, p: 0.075985}]
  polygon_area_m2: 0.0675
  polygons:
  - outer: [[-0.25, 2.65], [-0.25, 2.5], [-0.1, 2.5], [-0.1, 2.35], [0.05, 2.35], [0.05, 2.65]]
    holes: []
- id: 17
  class: balcony
  class_index: 7
  zone_value: 8
  place_name: ''
  area_m2: 0.0625
  cells: 25
  centroid: [-5.475, -3.925]
  words: [{word: living, p: 0.153856}, {word: entrance, p: 0.096028}, {word: chair, p: 0.084471}, {word: bedroom, p: 0.074861}, {word: shelf, p: 0.067037}]
  polygon_area_m2: 0.0625
  polygons:
  - outer: [[-5.6, -3.8], [-5.6, -4.05], [-5.35, -4.05], [-5.35, -3.8]]
    holes: []
- id: 18
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.06
  cells: 24
  centroid: [-5.4, -0.125]
  words: [{word: living, p: 0.253002}, {word: entrance, p: 0.194046}, {word: kitchen, p: 0.101528}, {word: chair, p: 0.100749}, {word: tv, p: 0.066021}]
  polygon_area_m2: 0.06
  polygons:
  - outer: [[-5.6, -0.05], [-5.6, -0.2], [-5.2, -0.2], [-5.2, -0.05]]
    holes: []
- id: 19
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0225
  cells: 9
  centroid: [-1.225, -0.875]
  words: [{word: living, p: 0.191435}, {word: kitchen, p: 0.150403}, {word: bedroom, p: 0.111524}, {word: shelf, p: 0.088394}, {word: chair, p: 0.074147}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-1.3, -0.8], [-1.3, -0.95], [-1.15, -0.95], [-1.15, -0.8]]
    holes: []
- id: 20
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0225
  cells: 9
  centroid: [-4.975, -3.125]
  words: [{word: entrance, p: 0.305997}, {word: living, p: 0.287835}, {word: chair, p: 0.121403}, {word: tv, p: 0.095587}, {word: table, p: 0.066413}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-5.05, -3.05], [-5.05, -3.2], [-4.9, -3.2], [-4.9, -3.05]]
    holes: []
- id: 21
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 0.0225
  cells: 9
  centroid: [-1.375, -0.875]
  words: [{word: living, p: 0.201851}, {word: kitchen, p: 0.165042}, {word: bedroom, p: 0.088375}, {word: chair, p: 0.078231}, {word: refrigerator, p: 0.07456}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-1.45, -0.8], [-1.45, -0.95], [-1.3, -0.95], [-1.3, -0.8]]
    holes: []
- id: 22
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 0.0225
  cells: 9
  centroid: [0.275, 3.025]
  words: [{word: living, p: 0.135581}, {word: bedroom, p: 0.115567}, {word: washroom, p: 0.113207}, {word: kitchen, p: 0.106256}, {word: shelf, p: 0.091556}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.2, 3.1], [0.2, 2.95], [0.35, 2.95], [0.35, 3.1]]
    holes: []
- id: 23
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 0.0225
  cells: 9
  centroid: [-0.625, 2.125]
  words: [{word: bedroom, p: 0.169128}, {word: washroom, p: 0.136682}, {word: living, p: 0.130652}, {word: shelf, p: 0.129803}, {word: kitchen, p: 0.110402}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-0.7, 2.2], [-0.7, 2.05], [-0.55, 2.05], [-0.55, 2.2]]
    holes: []
- id: 24
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: shower
  area_m2: 0.0225
  cells: 9
  centroid: [0.125, 4.075]
  words: [{word: toilet, p: 0.219958}, {word: shower, p: 0.185193}, {word: wall, p: 0.086265}, {word: living, p: 0.061061}, {word: washroom, p: 0.059745}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.05, 4.15], [0.05, 4.0], [0.2, 4.0], [0.2, 4.15]]
    holes: []
- id: 25
  class: washroom
  class_index: 5
  zone_value: 6
  place_name: washroom
  area_m2: 0.0225
  cells: 9
  centroid: [0.275, 3.175]
  words: [{word: living, p: 0.126146}, {word: washroom, p: 0.11372}, {word: bedroom, p: 0.106857}, {word: kitchen, p: 0.099564}, {word: shelf, p: 0.086155}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.2, 3.25], [0.2, 3.1], [0.35, 3.1], [0.35, 3.25]]
    holes: []
