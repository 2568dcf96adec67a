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
  area_m2: 11.7175
- index: 1
  class: kitchen
  zone_value: 2
  place_words: [kitchen, dining, dining_room]
  area_m2: 9.4525
- index: 2
  class: bedroom
  zone_value: 3
  place_words: [bedroom, bed_room]
  area_m2: 12.58
- index: 3
  class: bathroom
  zone_value: 4
  place_words: [shower, bath, bathroom, shower_room]
  area_m2: 0.09
- index: 4
  class: toilet
  zone_value: 5
  place_words: [toilet, restroom, lavatory, wc]
  area_m2: 5.24
- index: 5
  class: washroom
  zone_value: 6
  place_words: [washroom, washing_room, dressing_room]
  area_m2: 2.395
- index: 6
  class: closet
  zone_value: 7
  place_words: [closet, wardrobe, storage]
  area_m2: 0.0
- index: 7
  class: balcony
  zone_value: 8
  place_words: [balcony, veranda]
  area_m2: 0.1
- index: 8
  class: corridor
  zone_value: 9
  place_words: [corridor, hall, hallway]
  area_m2: 0.0
- index: 9
  class: entrance
  zone_value: 10
  place_words: [entrance, genkan, entryway]
  area_m2: 4.98
regions:
- id: 1
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 11.2975
  cells: 4519
  centroid: [-2.7324, -2.5579]
  words: [{word: living, p: 0.488641}, {word: chair, p: 0.168159}, {word: kitchen, p: 0.102755}, {word: table, p: 0.08901}, {word: entrance, p: 0.022885}]
  polygon_area_m2: 11.2975
  polygons:
  - outer: [[-3.85, -0.35], [-3.85, -0.65], [-3.7, -0.65], [-3.7, -0.8], [-3.55, -0.8], [-3.55, -1.25], [-3.85, -1.25], [-3.85, -1.55], [-4.0, -1.55], [-4.0, -1.85], [-4.15, -1.85], [-4.15, -2.0], [-4.3, -2.0], [-4.3, -2.15], [-4.45, -2.15], [-4.45, -2.45], [-4.75, -2.45], [-4.75, -3.65], [-5.05, -3.65], [-5.05, -3.95], [-5.35, -3.95], [-5.35, -4.05], [-0.9, -4.05], [-0.9, -1.55], [-1.15, -1.55], [-1.15, -1.4], [-0.9, -1.4], [-0.9, -1.25], [-1.45, -1.25], [-1.45, -0.65], [-2.05, -0.65], [-2.05, -0.8], [-2.5, -0.8], [-2.5, -0.95], [-2.95, -0.95], [-2.95, -0.8], [-3.1, -0.8], [-3.1, -0.65], [-3.55, -0.65], [-3.55, -0.35]]
    holes: []
- id: 2
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 10.585
  cells: 4234
  centroid: [0.0595, -0.921]
  words: [{word: bedroom, p: 0.359774}, {word: shelf, p: 0.272972}, {word: wall, p: 0.100872}, {word: bed, p: 0.099368}, {word: living, p: 0.024679}]
  polygon_area_m2: 10.6375
  polygons:
  - outer: [[-1.45, 1.0], [-1.45, 0.85], [-1.6, 0.85], [-1.6, 0.7], [-1.45, 0.7], [-1.45, -0.2], [-1.3, -0.2], [-1.3, -0.65], [-1.45, -0.65], [-1.45, -1.25], [-0.9, -1.25], [-0.9, -0.45], [-0.75, -0.45], [-0.75, -3.35], [1.25, -3.35], [1.25, 1.2], [-0.95, 1.25], [-1.0, 1.15], [-1.15, 1.15], [-1.15, 1.0]]
    holes: []
- id: 3
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 9.0025
  cells: 3601
  centroid: [-3.3253, 0.629]
  words: [{word: kitchen, p: 0.47304}, {word: refrigerator, p: 0.180554}, {word: living, p: 0.149903}, {word: wall, p: 0.067822}, {word: chair, p: 0.016597}]
  polygon_area_m2: 9.0262
  polygons:
  - outer: [[-1.3, -0.65], [-1.3, -0.2], [-1.45, -0.2], [-1.45, 0.7], [-1.6, 0.7], [-1.6, 1.0], [-1.75, 1.0], [-1.75, 1.45], [-1.9, 1.45], [-1.9, 1.6], [-2.05, 1.6], [-2.05, 2.2], [-2.2, 2.2], [-2.2, 2.5], [-2.35, 2.5], [-2.35, 2.65], [-2.75, 2.65], [-2.8, 1.6], [-5.6, 1.6], [-5.6, -0.05], [-4.3, -0.05], [-4.3, -0.2], [-4.15, -0.2], [-4.15, -0.35], [-3.55, -0.35], [-3.55, -0.65], [-3.1, -0.65], [-3.1, -0.8], [-2.95, -0.8], [-2.95, -0.95], [-2.5, -0.95], [-2.5, -0.8], [-2.05, -0.8], [-2.05, -0.65]]
    holes: []
- id: 4
  class: toilet
  class_index: 4
  zone_value: 5
  place_name: toilet
  area_m2: 5.24
  cells: 2096
  centroid: [-1.2269, 3.9996]
  words: [{word: toilet, p: 0.309741}, {word: shower, p: 0.244495}, {word: living, p: 0.103321}, {word: wall, p: 0.095316}, {word: washroom, p: 0.033355}]
  polygon_area_m2: 5.24
  polygons:
  - outer: [[-2.75, 4.8], [-2.75, 2.65], [-2.35, 2.65], [-2.35, 2.8], [-2.2, 2.8], [-2.2, 2.95], [-2.05, 2.95], [-2.05, 3.1], [-1.9, 3.1], [-1.9, 3.25], [-0.7, 3.25], [-0.7, 3.55], [0.65, 3.55], [0.65, 4.8]]
    holes: []
- id: 5
  class: entrance
  class_index: 9
  zone_value: 10
  place_name: entrance
  area_m2: 4.98
  cells: 1992
  centroid: [-4.8468, -1.6295]
  words: [{word: entrance, p: 0.583994}, {word: tv, p: 0.17492}, {word: living, p: 0.059282}, {word: chair, p: 0.026587}, {word: kitchen, p: 0.02534}]
  polygon_area_m2: 4.98
  polygons:
  - outer: [[-4.3, -0.05], [-5.35, -0.05], [-5.35, -0.2], [-5.6, -0.2], [-5.6, -3.65], [-5.35, -3.65], [-5.35, -3.95], [-5.05, -3.95], [-5.05, -3.65], [-4.75, -3.65], [-4.75, -2.45], [-4.45, -2.45], [-4.45, -2.15], [-4.3, -2.15], [-4.3, -2.0], [-4.15, -2.0], [-4.15, -1.85], [-4.0, -1.85], [-4.0, -1.55], [-3.85, -1.55], [-3.85, -1.25], [-3.55, -1.25], [-3.55, -0.8], [-3.7, -0.8], [-3.7, -0.65], [-3.85, -0.65], [-3.85, -0.35], [-4.15, -0.35], [-4.15, -0.2], [-4.3, -0.2]]
    holes: []
- id: 6
  class: washroom
  class_index: 5
  zone_value: 6
  place_name: washroom
  area_m2: 2.395
  cells: 958
  centroid: [-1.5157, 2.1772]
  words: [{word: washroom, p: 0.41988}, {word: shower, p: 0.228409}, {word: kitchen, p: 0.043232}, {word: living, p: 0.041743}, {word: bedroom, p: 0.037066}]
  polygon_area_m2: 2.3963
  polygons:
  - outer: [[-1.9, 3.25], [-1.9, 3.1], [-2.05, 3.1], [-2.05, 2.95], [-2.2, 2.95], [-2.2, 2.8], [-2.35, 2.8], [-2.35, 2.5], [-2.2, 2.5], [-2.2, 2.2], [-2.05, 2.2], [-2.05, 1.6], [-1.9, 1.6], [-1.9, 1.45], [-1.75, 1.45], [-1.75, 1.0], [-1.6, 1.0], [-1.6, 0.85], [-1.45, 0.85], [-1.45, 1.0], [-1.15, 1.0], [-1.15, 1.45], [-0.9, 1.45], [-0.85, 1.9], [-0.55, 1.9], [-0.55, 2.05], [-0.85, 2.05], [-0.85, 2.35], [-1.0, 2.35], [-1.0, 2.5], [-0.85, 2.5], [-0.85, 2.65], [-1.15, 2.65], [-1.15, 3.25]]
    holes: []
- id: 7
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 1.935
  cells: 774
  centroid: [-0.25, 2.9029]
  words: [{word: bedroom, p: 0.215988}, {word: shelf, p: 0.166774}, {word: living, p: 0.085678}, {word: wall, p: 0.077743}, {word: bed, p: 0.068347}]
  polygon_area_m2: 1.935
  polygons:
  - outer: [[-1.15, 3.1], [-1.15, 2.65], [-0.85, 2.65], [-0.85, 2.5], [-1.0, 2.5], [-1.0, 2.35], [-0.85, 2.35], [-0.85, 2.05], [-0.25, 2.05], [-0.25, 2.35], [0.05, 2.35], [0.05, 2.65], [0.65, 2.65], [0.65, 3.55], [-0.7, 3.55], [-0.7, 3.25], [-1.0, 3.25], [-1.0, 3.1]]
    holes: []
- id: 8
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 0.45
  cells: 180
  centroid: [-0.04, 1.9525]
  words: [{word: kitchen, p: 0.215027}, {word: living, p: 0.210477}, {word: washroom, p: 0.087678}, {word: refrigerator, p: 0.082871}, {word: chair, p: 0.067778}]
  polygon_area_m2: 0.45
  polygons:
  - outer: [[-0.85, 1.75], [0.5, 1.75], [0.5, 1.9], [0.35, 1.9], [0.35, 2.05], [0.65, 2.05], [0.65, 2.2], [-0.25, 2.2], [-0.25, 2.05], [-0.55, 2.05], [-0.55, 1.9], [-0.85, 1.9]]
    holes:
    - [[-0.25, 2.05], [-0.1, 2.05], [-0.1, 1.9], [-0.25, 1.9]]
- id: 9
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.2925
  cells: 117
  centroid: [0.2635, 2.4019]
  words: [{word: living, p: 0.203428}, {word: kitchen, p: 0.169168}, {word: bedroom, p: 0.08104}, {word: washroom, p: 0.07937}, {word: chair, p: 0.071274}]
  polygon_area_m2: 0.2925
  polygons:
  - outer: [[-0.25, 2.35], [-0.25, 2.2], [0.65, 2.2], [0.65, 2.35], [0.5, 2.35], [0.5, 2.5], [0.65, 2.5], [0.65, 2.65], [0.05, 2.65], [0.05, 2.35]]
    holes: []
- id: 10
  class: balcony
  class_index: 7
  zone_value: 8
  place_name: ''
  area_m2: 0.1
  cells: 40
  centroid: [-5.475, -3.85]
  words: [{word: entrance, p: 0.127267}, {word: living, p: 0.12593}, {word: shower, p: 0.07493}, {word: toilet, p: 0.06928}, {word: kitchen, p: 0.069125}]
  polygon_area_m2: 0.1
  polygons:
  - outer: [[-5.6, -3.65], [-5.6, -4.05], [-5.35, -4.05], [-5.35, -3.65]]
    holes: []
- id: 11
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0675
  cells: 27
  centroid: [0.525, 1.925]
  words: [{word: living, p: 0.215236}, {word: kitchen, p: 0.18229}, {word: chair, p: 0.076566}, {word: washroom, p: 0.076471}, {word: refrigerator, p: 0.074316}]
  polygon_area_m2: 0.0675
  polygons:
  - outer: [[0.35, 2.05], [0.35, 1.9], [0.5, 1.9], [0.5, 1.75], [0.65, 1.75], [0.65, 2.05]]
    holes: []
- id: 12
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0675
  cells: 27
  centroid: [-1.0343, 1.312]
  words: [{word: washroom, p: 0.179358}, {word: shower, p: 0.113178}, {word: bedroom, p: 0.08281}, {word: living, p: 0.078477}, {word: shelf, p: 0.07263}]
  polygon_area_m2: 0.07
  polygons:
  - outer: [[-1.15, 1.45], [-1.15, 1.15], [-1.0, 1.15], [-0.9, 1.25], [-0.9, 1.45]]
    holes: []
- id: 13
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0375
  cells: 15
  centroid: [-5.475, -0.125]
  words: [{word: entrance, p: 0.223684}, {word: living, p: 0.199774}, {word: kitchen, p: 0.106552}, {word: tv, p: 0.078031}, {word: chair, p: 0.0739}]
  polygon_area_m2: 0.0375
  polygons:
  - outer: [[-5.6, -0.05], [-5.6, -0.2], [-5.35, -0.2], [-5.35, -0.05]]
    holes: []
- id: 14
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 0.0375
  cells: 15
  centroid: [-1.025, -1.475]
  words: [{word: living, p: 0.186384}, {word: bedroom, p: 0.149688}, {word: shelf, p: 0.117792}, {word: kitchen, p: 0.087727}, {word: chair, p: 0.070863}]
  polygon_area_m2: 0.0375
  polygons:
  - outer: [[-1.15, -1.4], [-1.15, -1.55], [-0.9, -1.55], [-0.9, -1.4]]
    holes: []
- id: 15
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0225
  cells: 9
  centroid: [-0.175, 1.975]
  words: [{word: living, p: 0.237704}, {word: kitchen, p: 0.217394}, {word: washroom, p: 0.086933}, {word: refrigerator, p: 0.08242}, {word: chair, p: 0.077624}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-0.25, 2.05], [-0.25, 1.9], [-0.1, 1.9], [-0.1, 2.05]]
    holes: []
- id: 16
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 0.0225
  cells: 9
  centroid: [0.575, 2.425]
  words: [{word: living, p: 0.167876}, {word: kitchen, p: 0.146502}, {word: bedroom, p: 0.112919}, {word: shelf, p: 0.090278}, {word: washroom, p: 0.071639}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.5, 2.5], [0.5, 2.35], [0.65, 2.35], [0.65, 2.5]]
    holes: []
- id: 17
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0225
  cells: 9
  centroid: [-1.075, 3.175]
  words: [{word: bedroom, p: 0.125607}, {word: shower, p: 0.121077}, {word: washroom, p: 0.111772}, {word: shelf, p: 0.101436}, {word: toilet, p: 0.096563}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-1.15, 3.25], [-1.15, 3.1], [-1.0, 3.1], [-1.0, 3.25]]
    holes: []
