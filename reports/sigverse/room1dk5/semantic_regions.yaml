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
  area_m2: 11.41
- index: 1
  class: kitchen
  zone_value: 2
  place_words: [kitchen, dining, dining_room]
  area_m2: 10.015
- index: 2
  class: bedroom
  zone_value: 3
  place_words: [bedroom, bed_room]
  area_m2: 11.7475
- index: 3
  class: bathroom
  zone_value: 4
  place_words: [shower, bath, bathroom, shower_room]
  area_m2: 0.1875
- index: 4
  class: toilet
  zone_value: 5
  place_words: [toilet, restroom, lavatory, wc]
  area_m2: 5.555
- index: 5
  class: washroom
  zone_value: 6
  place_words: [washroom, washing_room, dressing_room]
  area_m2: 2.59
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
  area_m2: 4.95
regions:
- id: 1
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 11.245
  cells: 4498
  centroid: [-2.7249, -2.5805]
  words: [{word: living, p: 0.495631}, {word: chair, p: 0.203153}, {word: table, p: 0.107437}, {word: entrance, p: 0.025808}, {word: kitchen, p: 0.023709}]
  polygon_area_m2: 11.245
  polygons:
  - outer: [[-3.55, -0.65], [-3.55, -1.25], [-3.7, -1.25], [-3.7, -1.55], [-3.85, -1.55], [-3.85, -1.7], [-4.0, -1.7], [-4.0, -1.85], [-4.15, -1.85], [-4.15, -2.0], [-4.45, -2.0], [-4.45, -2.45], [-4.75, -2.45], [-4.75, -3.35], [-5.05, -3.35], [-5.05, -4.05], [-0.9, -4.05], [-0.9, -1.55], [-1.15, -1.55], [-1.15, -1.4], [-0.9, -1.4], [-0.9, -1.25], [-1.45, -1.25], [-1.45, -1.1], [-1.3, -1.1], [-1.3, -0.95], [-1.45, -0.95], [-1.45, -0.8], [-1.3, -0.8], [-1.3, -0.65], [-2.05, -0.65], [-2.05, -0.8], [-2.5, -0.8], [-2.5, -0.95], [-2.95, -0.95], [-2.95, -0.8], [-3.1, -0.8], [-3.1, -0.65]]
    holes: []
- id: 2
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 10.405
  cells: 4162
  centroid: [0.0837, -0.9338]
  words: [{word: bedroom, p: 0.36652}, {word: shelf, p: 0.27769}, {word: wall, p: 0.101907}, {word: bed, p: 0.100029}, {word: living, p: 0.022568}]
  polygon_area_m2: 10.4575
  polygons:
  - outer: [[-1.15, 1.15], [-1.15, 1.0], [-1.3, 1.0], [-1.3, 0.85], [-1.45, 0.85], [-1.45, -0.05], [-1.3, -0.05], [-1.3, -0.2], [-1.15, -0.2], [-1.15, -0.65], [-1.3, -0.65], [-1.3, -0.8], [-1.45, -0.8], [-1.45, -0.95], [-1.3, -0.95], [-1.3, -1.1], [-1.45, -1.1], [-1.45, -1.25], [-0.9, -1.25], [-0.9, -0.45], [-0.75, -0.45], [-0.75, -3.35], [1.25, -3.35], [1.25, 1.2], [-0.95, 1.25], [-1.0, 1.15]]
    holes: []
- id: 3
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 9.0925
  cells: 3637
  centroid: [-3.3042, 0.6179]
  words: [{word: kitchen, p: 0.464969}, {word: living, p: 0.188883}, {word: refrigerator, p: 0.159563}, {word: wall, p: 0.060242}, {word: chair, p: 0.018333}]
  polygon_area_m2: 9.1162
  polygons:
  - outer: [[-1.15, -0.65], [-1.15, -0.2], [-1.3, -0.2], [-1.3, -0.05], [-1.45, -0.05], [-1.45, 0.85], [-1.6, 0.85], [-1.6, 1.0], [-1.75, 1.0], [-1.75, 1.3], [-1.9, 1.3], [-1.9, 1.6], [-2.05, 1.6], [-2.05, 2.2], [-2.2, 2.2], [-2.2, 2.5], [-2.35, 2.5], [-2.35, 2.65], [-2.75, 2.65], [-2.8, 1.6], [-5.6, 1.6], [-5.6, -0.05], [-4.3, -0.05], [-4.3, -0.2], [-4.15, -0.2], [-4.15, -0.35], [-3.55, -0.35], [-3.55, -0.65], [-3.1, -0.65], [-3.1, -0.8], [-2.95, -0.8], [-2.95, -0.95], [-2.5, -0.95], [-2.5, -0.8], [-2.05, -0.8], [-2.05, -0.65]]
    holes: []
- id: 4
  class: toilet
  class_index: 4
  zone_value: 5
  place_name: toilet
  area_m2: 5.555
  cells: 2222
  centroid: [-1.1685, 3.9613]
  words: [{word: toilet, p: 0.293239}, {word: shower, p: 0.186199}, {word: living, p: 0.147666}, {word: wall, p: 0.137779}, {word: washroom, p: 0.037923}]
  polygon_area_m2: 5.555
  polygons:
  - outer: [[-2.75, 4.8], [-2.75, 2.65], [-2.35, 2.65], [-2.35, 2.8], [-2.2, 2.8], [-2.2, 2.95], [-2.05, 2.95], [-2.05, 3.1], [-1.9, 3.1], [-1.9, 3.25], [0.5, 3.25], [0.5, 3.55], [0.65, 3.55], [0.65, 3.7], [0.5, 3.7], [0.5, 3.85], [0.65, 3.85], [0.65, 4.0], [0.5, 4.0], [0.5, 4.15], [0.65, 4.15], [0.65, 4.8]]
    holes: []
- id: 5
  class: entrance
  class_index: 9
  zone_value: 10
  place_name: entrance
  area_m2: 4.95
  cells: 1980
  centroid: [-4.8273, -1.5849]
  words: [{word: entrance, p: 0.579633}, {word: tv, p: 0.173472}, {word: living, p: 0.06327}, {word: chair, p: 0.030739}, {word: table, p: 0.020874}]
  polygon_area_m2: 4.95
  polygons:
  - outer: [[-4.3, -0.05], [-5.35, -0.05], [-5.35, -0.2], [-5.6, -0.2], [-5.6, -3.65], [-5.2, -3.65], [-5.2, -3.8], [-5.35, -3.8], [-5.35, -3.95], [-5.2, -3.95], [-5.2, -4.05], [-5.05, -4.05], [-5.05, -3.35], [-4.75, -3.35], [-4.75, -2.45], [-4.45, -2.45], [-4.45, -2.0], [-4.15, -2.0], [-4.15, -1.85], [-4.0, -1.85], [-4.0, -1.7], [-3.85, -1.7], [-3.85, -1.55], [-3.7, -1.55], [-3.7, -1.25], [-3.55, -1.25], [-3.55, -0.65], [-3.85, -0.65], [-3.85, -0.35], [-4.15, -0.35], [-4.15, -0.2], [-4.3, -0.2]]
    holes: []
- id: 6
  class: washroom
  class_index: 5
  zone_value: 6
  place_name: washroom
  area_m2: 2.5675
  cells: 1027
  centroid: [-1.4933, 2.168]
  words: [{word: washroom, p: 0.42161}, {word: shower, p: 0.254401}, {word: toilet, p: 0.056245}, {word: living, p: 0.041807}, {word: kitchen, p: 0.033973}]
  polygon_area_m2: 2.5725
  polygons:
  - outer: [[-1.9, 3.25], [-1.9, 3.1], [-2.05, 3.1], [-2.05, 2.95], [-2.2, 2.95], [-2.2, 2.8], [-2.35, 2.8], [-2.35, 2.5], [-2.2, 2.5], [-2.2, 2.2], [-2.05, 2.2], [-2.05, 1.6], [-1.9, 1.6], [-1.9, 1.3], [-1.75, 1.3], [-1.75, 1.0], [-1.6, 1.0], [-1.6, 0.85], [-1.3, 0.85], [-1.3, 1.0], [-1.15, 1.0], [-1.15, 1.3], [-0.9, 1.3], [-0.85, 1.9], [-0.55, 1.9], [-0.55, 2.05], [-0.85, 2.05], [-0.85, 2.65], [-1.0, 2.65], [-1.0, 3.1], [-1.15, 3.1], [-1.15, 3.25]]
    holes: []
- id: 7
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 1.2825
  cells: 513
  centroid: [-0.2855, 2.7803]
  words: [{word: bedroom, p: 0.191163}, {word: shelf, p: 0.146504}, {word: shower, p: 0.098348}, {word: living, p: 0.088913}, {word: washroom, p: 0.086835}]
  polygon_area_m2: 1.2825
  polygons:
  - outer: [[-1.0, 3.1], [-1.0, 2.65], [-0.85, 2.65], [-0.85, 2.05], [-0.55, 2.05], [-0.55, 2.2], [-0.4, 2.2], [-0.4, 2.35], [0.05, 2.35], [0.05, 2.65], [0.65, 2.65], [0.65, 3.1], [0.35, 3.1], [0.35, 3.25], [-0.85, 3.25], [-0.85, 3.1]]
    holes:
    - [[0.35, 2.95], [0.5, 2.95], [0.5, 2.8], [0.35, 2.8]]
- id: 8
  class: kitchen
  class_index: 1
  zone_value: 2
  place_name: kitchen
  area_m2: 0.9225
  cells: 369
  centroid: [0.0848, 2.1213]
  words: [{word: kitchen, p: 0.204355}, {word: living, p: 0.187043}, {word: shower, p: 0.102715}, {word: washroom, p: 0.078015}, {word: refrigerator, p: 0.075854}]
  polygon_area_m2: 0.9225
  polygons:
  - outer: [[0.65, 2.65], [0.05, 2.65], [0.05, 2.35], [-0.4, 2.35], [-0.4, 2.2], [-0.55, 2.2], [-0.55, 1.9], [-0.85, 1.9], [-0.85, 1.75], [0.65, 1.75]]
    holes: []
- id: 9
  class: balcony
  class_index: 7
  zone_value: 8
  place_name: ''
  area_m2: 0.1
  cells: 40
  centroid: [-5.475, -3.85]
  words: [{word: living, p: 0.134598}, {word: entrance, p: 0.127364}, {word: shower, p: 0.103074}, {word: toilet, p: 0.102705}, {word: chair, p: 0.068928}]
  polygon_area_m2: 0.1
  polygons:
  - outer: [[-5.6, -3.65], [-5.6, -4.05], [-5.35, -4.05], [-5.35, -3.65]]
    holes: []
- id: 10
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.09
  cells: 36
  centroid: [-3.7, -0.5]
  words: [{word: living, p: 0.289921}, {word: entrance, p: 0.186731}, {word: kitchen, p: 0.147031}, {word: chair, p: 0.103114}, {word: tv, p: 0.060043}]
  polygon_area_m2: 0.09
  polygons:
  - outer: [[-3.85, -0.35], [-3.85, -0.65], [-3.55, -0.65], [-3.55, -0.35]]
    holes: []
- id: 11
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.045
  cells: 18
  centroid: [0.5, 3.175]
  words: [{word: shower, p: 0.144361}, {word: toilet, p: 0.127225}, {word: bedroom, p: 0.096206}, {word: living, p: 0.094218}, {word: entrance, p: 0.086975}]
  polygon_area_m2: 0.045
  polygons:
  - outer: [[0.35, 3.25], [0.35, 3.1], [0.65, 3.1], [0.65, 3.25]]
    holes: []
- id: 12
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0375
  cells: 15
  centroid: [-5.475, -0.125]
  words: [{word: living, p: 0.215221}, {word: entrance, p: 0.211287}, {word: chair, p: 0.086014}, {word: kitchen, p: 0.070893}, {word: tv, p: 0.070729}]
  polygon_area_m2: 0.0375
  polygons:
  - outer: [[-5.6, -0.05], [-5.6, -0.2], [-5.35, -0.2], [-5.35, -0.05]]
    holes: []
- id: 13
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 0.0375
  cells: 15
  centroid: [-1.025, -1.475]
  words: [{word: living, p: 0.207027}, {word: bedroom, p: 0.14813}, {word: shelf, p: 0.115887}, {word: chair, p: 0.085094}, {word: wall, p: 0.067588}]
  polygon_area_m2: 0.0375
  polygons:
  - outer: [[-1.15, -1.4], [-1.15, -1.55], [-0.9, -1.55], [-0.9, -1.4]]
    holes: []
- id: 14
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.03
  cells: 12
  centroid: [-1.0458, 1.2333]
  words: [{word: shower, p: 0.241711}, {word: washroom, p: 0.200449}, {word: toilet, p: 0.150704}, {word: bedroom, p: 0.068997}, {word: shelf, p: 0.055497}]
  polygon_area_m2: 0.03
  polygons:
  - outer: [[-1.15, 1.15], [-1.0, 1.15], [-0.9, 1.3], [-1.15, 1.3]]
    holes: []
- id: 15
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.0225
  cells: 9
  centroid: [-5.275, -3.725]
  words: [{word: entrance, p: 0.240359}, {word: living, p: 0.221885}, {word: chair, p: 0.096867}, {word: tv, p: 0.082098}, {word: table, p: 0.05783}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-5.35, -3.65], [-5.35, -3.8], [-5.2, -3.8], [-5.2, -3.65]]
    holes: []
- id: 16
  class: bedroom
  class_index: 2
  zone_value: 3
  place_name: bedroom
  area_m2: 0.0225
  cells: 9
  centroid: [0.575, 3.325]
  words: [{word: toilet, p: 0.138089}, {word: shower, p: 0.12914}, {word: bedroom, p: 0.101485}, {word: entrance, p: 0.095899}, {word: living, p: 0.085913}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.5, 3.4], [0.5, 3.25], [0.65, 3.25], [0.65, 3.4]]
    holes: []
- id: 17
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0225
  cells: 9
  centroid: [0.575, 4.075]
  words: [{word: toilet, p: 0.257246}, {word: shower, p: 0.227527}, {word: living, p: 0.095426}, {word: wall, p: 0.077712}, {word: washroom, p: 0.06323}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.5, 4.15], [0.5, 4.0], [0.65, 4.0], [0.65, 4.15]]
    holes: []
- id: 18
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0225
  cells: 9
  centroid: [0.575, 3.775]
  words: [{word: toilet, p: 0.200937}, {word: shower, p: 0.186232}, {word: living, p: 0.086967}, {word: wall, p: 0.074411}, {word: entrance, p: 0.072698}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.5, 3.85], [0.5, 3.7], [0.65, 3.7], [0.65, 3.85]]
    holes: []
- id: 19
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0225
  cells: 9
  centroid: [0.575, 3.475]
  words: [{word: shower, p: 0.153155}, {word: toilet, p: 0.151554}, {word: bedroom, p: 0.097482}, {word: entrance, p: 0.091367}, {word: shelf, p: 0.078195}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.5, 3.55], [0.5, 3.4], [0.65, 3.4], [0.65, 3.55]]
    holes: []
- id: 20
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0225
  cells: 9
  centroid: [-1.075, 3.175]
  words: [{word: shower, p: 0.209792}, {word: toilet, p: 0.196791}, {word: washroom, p: 0.12025}, {word: living, p: 0.094238}, {word: wall, p: 0.068578}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-1.15, 3.25], [-1.15, 3.1], [-1.0, 3.1], [-1.0, 3.25]]
    holes: []
- id: 21
  class: bathroom
  class_index: 3
  zone_value: 4
  place_name: ''
  area_m2: 0.0225
  cells: 9
  centroid: [0.425, 2.875]
  words: [{word: living, p: 0.12821}, {word: shower, p: 0.12817}, {word: toilet, p: 0.10835}, {word: bedroom, p: 0.102893}, {word: kitchen, p: 0.083862}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[0.35, 2.95], [0.35, 2.8], [0.5, 2.8], [0.5, 2.95]]
    holes: []
- id: 22
  class: washroom
  class_index: 5
  zone_value: 6
  place_name: washroom
  area_m2: 0.0225
  cells: 9
  centroid: [-0.925, 3.175]
  words: [{word: shower, p: 0.190732}, {word: toilet, p: 0.154091}, {word: washroom, p: 0.151717}, {word: bedroom, p: 0.095745}, {word: living, p: 0.076778}]
  polygon_area_m2: 0.0225
  polygons:
  - outer: [[-1.0, 3.25], [-1.0, 3.1], [-0.85, 3.1], [-0.85, 3.25]]
    holes: []
- id: 23
  class: living_room
  class_index: 0
  zone_value: 1
  place_name: living
  area_m2: 0.015
  cells: 6
  centroid: [-5.275, -4.0]
  words: [{word: entrance, p: 0.176991}, {word: living, p: 0.164823}, {word: toilet, p: 0.080155}, {word: shower, p: 0.07988}, {word: chair, p: 0.076054}]
  polygon_area_m2: 0.015
  polygons:
  - outer: [[-5.35, -3.95], [-5.35, -4.05], [-5.2, -4.05], [-5.2, -3.95]]
    holes: []
