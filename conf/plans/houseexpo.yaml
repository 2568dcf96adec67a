# HouseExpo (SUNCG-derived) JSON plans in metres. Point `root` at the extracted HouseExpo/json/.
source: houseexpo
root: ../shared/data/houseexpo_samples
dep: ${.root}
seed: 0
splits:
  train: -1
  val: 1
  test: 1
classes: [living_room, kitchen, bedroom, bathroom, toilet, dining_room, office, storage, corridor, entrance, balcony, garage, room]
# SUNCG room type -> class; null drops the label.
category_map:
  Living_Room: living_room
  Kitchen: kitchen
  Bedroom: bedroom
  Child_Room: bedroom
  Guest_Room: bedroom
  Bathroom: bathroom
  Toilet: toilet
  Dining_Room: dining_room
  Office: office
  Storage: storage
  Wardrobe: storage
  Dressing_Room: storage
  Hallway: corridor
  Hall: corridor
  Lobby: entrance
  Entryway: entrance
  Balcony: balcony
  Terrace: balcony
  Loggia: balcony
  Garage: garage
  Room: room
  Gym: room
  Boiler_room: storage
  Aeration: null
  Freespace: null
