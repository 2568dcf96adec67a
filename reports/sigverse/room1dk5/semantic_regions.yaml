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
  area_m2: 13.6375
- index: 1
  class: kitchen
  zone_value: 2
  place_words: [kitchen, dining, dining_room]
  area_m2: 8.995
- index: 2
  class: bedroom
  zone_value: 3
  place_words: [bedroom, bed_room]
  area_m2: 11.4175
- index: 3
  class: bathroom
  zone_value: 4
  place_words: [shower, bath, bathroom, shower_room]
  area_m2: 0.09
- index: 4
  class: toilet
  zone_value: 5
  place_words: [toilet, restroom, lavatory, wc]
  area_m2: 5.5325
- index: 5
  class: washroom
  zone_value: 6
  place_words: [washroom, washing_room, dressing_room]
  area_m2: 2.2825
- index: 6
  class: closet
  zone_value: 7
  place_words: [closet, wardrobe, storage]
  area_m2: 0.0
- index: 7
  class: balcony
  zone_value: 8
  place_words: [balcony, veranda]
  area_m2: 0.1375
- index: 8
  class: corridor
  zone_value: 9
  place_words: [corridor, hall, hallway]
  area_m2: 0.0
- index: 9
  class: entrance
  zone_value: 10
  place_words: [entrance, genkan, entryway]
  area_m2: 4.4625
regions:
- id: 1
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 11.9875
  cells: 4795
  centroid: [-2.7863, -2.4837]
  words: [{word: living, p: 0.487774}, {word: chair, p: 0.167598}, {word: kitchen, p: 0.108361}, {word: table, p: 0.088823}, {word: entrance, p: 0.027442}]
  polygon_area_m2: 11.9875
  polygons:
  - outer: [[-4.75, -0.05], [-4.75, -0.2], [-4.3, -0.2], [-4.3, -0.35], [-4.15, -0.35], [-4.15, -0.65], [-3.85, -0.65], [-3.85, -0.8], [-3.7, -0.8], [-3.7, -0.95], [-3.55, -0.95], [-3.55, -1.4], [-3.7, -1.4], [-3.7, -1.55], [-3.85, -1.55], [-3.85, -1.7], [-4.0, -1.7], [-4.0, -1.85], [-4.15, -1.85], [-4.15, -2.0], [-4.3, -2.0], [-4.3, -2.15], [-4.45, -2.15], [-4.45, -2.45], [-4.75, -2.45], [-4.75, -3.35], [-5.05, -3.35], [-5.05, -3.65], [-5.35, -3.65], [-5.35, -4.05], [-0.9, -4.05], [-0.9, -1.25], [-1.15, -1.25], [-1.15, -0.8], [-1.3, -0.8], [-1.3, -0.65], [-1.75, -0.65], [-1.75, -0.8], [-2.2, -0.8], [-2.2, -0.95], [-2.35, -0.95], [-2.35, -0.8], [-2.8, -0.8], [-2.8, -0.95], [-2.95, -0.95], [-2.95, -0.65], [-3.25, -0.65], [-3.25, -0.5], [-3.4, -0.5], [-3.4, -0.35], [-3.85, -0.35], [-3.85, -0.2], [-3.7, -0.2], [-3.7, -0.05]]
    holes:
    - [[-1.45, -0.8], [-1.3, -0.8], [-1.3, -0.95], [-1.45, -0.95]]
- id: 2
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 10.0675
  cells: 4027
  centroid: [0.1302, -0.9603]
  words: [{word: bedroom, p: 0.372441}, {word: shelf, p: 0.282098}, {word: wall, p: 0.102428}, {word: bed, p: 0.101414}, {word: living, p: 0.021389}]
  polygon_area_m2: 10.12
  polygons:
  - outer: [[-1.15, 1.15], [-1.15, 0.85], [-1.3, 0.85], [-1.3, 0.55], [-1.15, 0.55], [-1.15, 0.4], [-1.3, 0.4], [-1.3, -0.05], [-1.15, -0.05], [-1.15, -1.25], [-0.9, -1.25], [-0.9, -0.45], [-0.75, -0.45], [-0.75, -3.35], [1.25, -3.35], [1.25, 1.2], [-0.95, 1.25], [-1.0, 1.15]]
    holes: []
- id: 3
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 8.95
  cells: 3580
  centroid: [-3.2014, 0.6414]
  words: [{word: kitchen, p: 0.472421}, {word: refrigerator, p: 0.17979}, {word: living, p: 0.158496}, {word: wall, p: 0.066761}, {word: chair, p: 0.01925}]
  polygon_area_m2: 8.9738
  polygons:
  - outer: [[-5.6, 1.6], [-5.6, 0.25], [-5.05, 0.25], [-5.05, -0.05], [-3.7, -0.05], [-3.7, -0.2], [-3.85, -0.2], [-3.85, -0.35], [-3.4, -0.35], [-3.4, -0.5], [-3.25, -0.5], [-3.25, -0.65], [-2.95, -0.65], [-2.95, -0.95], [-2.8, -0.95], [-2.8, -0.8], [-2.35, -0.8], [-2.35, -0.95], [-2.2, -0.95], [-2.2, -0.8], [-1.75, -0.8], [-1.75, -0.65], [-1.3, -0.65], [-1.3, -0.8], [-1.15, -0.8], [-1.15, -0.05], [-1.3, -0.05], [-1.3, 0.4], [-1.15, 0.4], [-1.15, 0.55], [-1.3, 0.55], [-1.3, 0.85], [-1.6, 0.85], [-1.6, 1.0], [-1.75, 1.0], [-1.75, 1.45], [-1.9, 1.45], [-1.9, 1.6], [-2.05, 1.6], [-2.05, 2.2], [-2.2, 2.2], [-2.2, 2.5], [-2.35, 2.5], [-2.35, 2.65], [-2.75, 2.65], [-2.8, 1.6]]
    holes: []
- id: 4
  class: toilet
  class_index: 4
  zone_value: 5
  place_name: toilet
  area_m2: 5.5325
  cells: 2213
  centroid: [-1.2116, 3.9597]
  words: [{word: toilet, p: 0.344056}, {word: shower, p: 0.270476}, {word: wall, p: 0.102795}, {word: living, p: 0.038406}, {word: washroom, p: 0.033761}]
  polygon_area_m2: 5.5325
  polygons:
  - outer: [[-2.75, 4.8], [-2.75, 2.65], [-2.2, 2.65], [-2.2, 2.8], [-2.05, 2.8], [-2.05, 2.95], [-1.9, 2.95], [-1.9, 3.1], [-1.75, 3.1], [-1.75, 3.25], [-1.45, 3.25], [-1.45, 3.1], [-1.15, 3.1], [-1.15, 3.25], [-0.55, 3.25], [-0.55, 3.4], [-0.4, 3.4], [-0.4, 3.55], [-0.25, 3.55], [-0.25, 3.4], [-0.1, 3.4], [-0.1, 3.55], [0.05, 3.55], [0.05, 3.25], [0.2, 3.25], [0.2, 3.4], [0.35, 3.4], [0.35, 3.55], [0.65, 3.55], [0.65, 4.8]]
    holes: []
- id: 5
  class: entrance
  class_index: 9
  zone_value: 10
  place_name: entrance
  area_m2: 4.4625
  cells: 1785
  centroid: [-4.8314, -1.6144]
  words: [{word: entrance, p: 0.592594}, {word: tv, p: 0.177101}, {word: living, p: 0.061775}, {word: chair, p: 0.027585}, {word: kitchen, p: 0.021334}]
  polygon_area_m2: 4.4625
  polygons:
  - outer: [[-4.75, -0.05], [-4.9, -0.05], [-4.9, -0.2], [-5.2, -0.2], [-5.2, -0.35], [-5.6, -0.35], [-5.6, -3.35], [-5.35, -3.35], [-5.35, -3.65], [-5.05, -3.65], [-5.05, -3.35], [-4.75, -3.35], [-4.75, -2.45], [-4.45, -2.45], [-4.45, -2.15], [-4.3, -2.15], [-4.3, -2.0], [-4.15, -2.0], [-4.15, -1.85], [-4.0, -1.85], [-4.0, -1.7], [-3.85, -1.7], [-3.85, -1.55], [-3.7, -1.55], [-3.7, -1.4], [-3.55, -1.4], [-3.55, -0.95], [-3.7, -0.95], [-3.7, -0.8], [-3.85, -0.8], [-3.85, -0.65], [-4.15, -0.65], [-4.15, -0.35], [-4.3, -0.35], [-4.3, -0.2], [-4.75, -0.2]]
    holes: []
- id: 6
  class: washroom
  class_index: 5
  zone_value: 6
  place_name: washroom
  area_m2: 2.2825
  cells: 913
  centroid: [-1.496, 2.097]
  words: [{word: washroom, p: 0.36911}, {word: shower, p: 0.20118}, {word: living, p: 0.131687}, {word: kitchen, p: 0.045618}, {word: bedroom, p: 0.030145}]
  polygon_area_m2: 2.2837
  polygons:
  - outer: [[-1.6, 3.25], [-1.6, 3.1], [-1.9, 3.1], [-1.9, 2.95], [-2.05, 2.95], [-2.05, 2.8], [-2.2, 2.8], [-2.2, 2.65], [-2.35, 2.65], [-2.35, 2.5], [-2.2, 2.5], [-2.2, 2.2], [-2.05, 2.2], [-2.05, 1.6], [-1.9, 1.6], [-1.9, 1.45], [-1.75, 1.45], [-1.75, 1.0], [-1.6, 1.0], [-1.6, 0.85], [-1.15, 0.85], [-1.15, 1.45], [-0.9, 1.45], [-0.85, 1.9], [-0.7, 1.9], [-0.7, 2.05], [-0.85, 2.05], [-0.85, 2.65], [-1.15, 2.65], [-1.15, 3.1], [-1.45, 3.1], [-1.45, 3.25]]
    holes: []
- id: 7
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 1.3275
  cells: 531
  centroid: [-0.3555, 2.9055]
  words: [{word: bedroom, p: 0.194253}, {word: shelf, p: 0.149873}, {word: living, p: 0.121949}, {word: wall, p: 0.072325}, {word: shower, p: 0.064716}]
  polygon_area_m2: 1.3275
  polygons:
  - outer: [[0.65, 3.55], [0.35, 3.55], [0.35, 3.4], [0.2, 3.4], [0.2, 3.1], [0.05, 3.1], [0.05, 3.55], [-0.1, 3.55], [-0.1, 3.4], [-0.25, 3.4], [-0.25, 3.55], [-0.4, 3.55], [-0.4, 3.4], [-0.55, 3.4], [-0.55, 3.25], [-1.0, 3.25], [-1.0, 3.1], [-1.15, 3.1], [-1.15, 2.65], [-0.85, 2.65], [-0.85, 2.05], [-0.7, 2.05], [-0.7, 1.75], [-0.55, 1.75], [-0.55, 2.35], [-0.25, 2.35], [-0.25, 2.95], [0.65, 2.95]]
    holes: []
- id: 8
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 1.2375
  cells: 495
  centroid: [0.1168, 2.2995]
  words: [{word: living, p: 0.266336}, {word: kitchen, p: 0.16237}, {word: chair, p: 0.084785}, {word: bedroom, p: 0.084372}, {word: shelf, p: 0.066745}]
  polygon_area_m2: 1.2375
  polygons:
  - outer: [[-0.25, 2.95], [-0.25, 2.35], [-0.55, 2.35], [-0.55, 1.75], [0.65, 1.75], [0.65, 2.95]]
    holes:
    - [[-0.1, 2.8], [0.05, 2.8], [0.05, 2.65], [-0.1, 2.65]]
- id: 9
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.33
  cells: 132
  centroid: [-5.3148, -0.0398]
  words: [{word: living, p: 0.296997}, {word: kitchen, p: 0.175476}, {word: entrance, p: 0.1258}, {word: chair, p: 0.097582}, {word: refrigerator, p: 0.058333}]
  polygon_area_m2: 0.33
  polygons:
  - outer: [[-5.6, 0.25], [-5.6, -0.35], [-5.2, -0.35], [-5.2, -0.2], [-4.9, -0.2], [-4.9, -0.05], [-5.05, -0.05], [-5.05, 0.25]]
    holes: []
- id: 10
  class: balcony
  class_index: 7
  zone_value: 8
  place_name: ''
  area_m2: 0.1375
  cells: 55
  centroid: [-5.475, -3.775]
  words: [{word: living, p: 0.158238}, {word: entrance, p: 0.115262}, {word: chair, p: 0.076826}, {word: bedroom, p: 0.071339}, {word: kitchen, p: 0.070374}]
  polygon_area_m2: 0.1375
  polygons:
  - outer: [[-5.6, -3.5], [-5.6, -4.05], [-5.35, -4.05], [-5.35, -3.5]]
    holes: []
- id: 11
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0675
  cells: 27
  centroid: [-1.0343, 1.312]
  words: [{word: washroom, p: 0.193632}, {word: shower, p: 0.118291}, {word: living, p: 0.113724}, {word: kitchen, p: 0.078322}, {word: bedroom, p: 0.061762}]
  polygon_area_m2: 0.07
  polygons:
  - outer: [[-1.15, 1.45], [-1.15, 1.15], [-1.0, 1.15], [-0.9, 1.25], [-0.9, 1.45]]
    holes: []
- id: 12
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0375
  cells: 15
  centroid: [-5.475, -3.425]
  words: [{word: entrance, p: 0.170286}, {word: living, p: 0.151882}, {word: tv, p: 0.073514}, {word: chair, p: 0.071905}, {word: bedroom, p: 0.066428}]
  polygon_area_m2: 0.0375
  polygons:
  - outer: [[-5.6, -3.35], [-5.6, -3.5], [-5.35, -3.5], [-5.35, -3.35]]
    holes: []
- id: 13
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0225
  cells: 9
  centroid: [-1.675, 3.175]
  words: [{word: living, p: 0.214069}, {word: shower, p: 0.166637}, {word: washroom, p: 0.154707}, {word: toilet, p: 0.124705}, {word: chair, p: 0.070909}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-1.75, 3.25], [-1.75, 3.1], [-1.6, 3.1], [-1.6, 3.25]]
    holes: []
- id: 14
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0225
  cells: 9
  centroid: [0.125, 3.175]
  words: [{word: living, p: 0.195655}, {word: bedroom, p: 0.123554}, {word: shelf, p: 0.097614}, {word: kitchen, p: 0.079394}, {word: chair, p: 0.071906}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.05, 3.25], [0.05, 3.1], [0.2, 3.1], [0.2, 3.25]]
    holes: []
- id: 15
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 0.0225
  cells: 9
  centroid: [-0.775, 1.825]
  words: [{word: kitchen, p: 0.158056}, {word: living, p: 0.14719}, {word: bedroom, p: 0.111308}, {word: washroom, p: 0.108825}, {word: shelf, p: 0.088511}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-0.85, 1.9], [-0.85, 1.75], [-0.7, 1.75], [-0.7, 1.9]]
    holes: []
- id: 16
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 0.0225
  cells: 9
  centroid: [-1.375, -0.875]
  words: [{word: living, p: 0.23457}, {word: kitchen, p: 0.224278}, {word: refrigerator, p: 0.08268}, {word: chair, p: 0.073021}, {word: bedroom, p: 0.068919}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-1.45, -0.8], [-1.45, -0.95], [-1.3, -0.95], [-1.3, -0.8]]
    holes: []
- id: 17
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 0.0225
  cells: 9
  centroid: [-0.025, 2.725]
  words: [{word: living, p: 0.231902}, {word: bedroom, p: 0.163799}, {word: shelf, p: 0.125828}, {word: kitchen, p: 0.082297}, {word: chair, p: 0.078492}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-0.1, 2.8], [-0.1, 2.65], [0.05, 2.65], [0.05, 2.8]]
    holes: []
- id: 18
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0225
  cells: 9
  centroid: [-1.075, 3.175]
  words: [{word: living, p: 0.142619}, {word: shower, p: 0.128253}, {word: toilet, p: 0.119301}, {word: bedroom, p: 0.09205}, {word: washroom, p: 0.090558}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-1.15, 3.25], [-1.15, 3.1], [-1.0, 3.1], [-1.0, 3.25]]
    holes: []
