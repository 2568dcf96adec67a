# Class -> the words people use for it in the SIGVerse sessions (SpCoMapping data set).
# Used to align learned concepts with the generator's classes; classes of the checkpoint not
# listed here fall back to their name's tokens (living_room -> living), words not listed are
# ordinary words (open vocabulary).
living_room: [living, living_room, lounge, sofa_room]
kitchen: [kitchen, dining, dining_room]
bedroom: [bedroom, bed_room]
bathroom: [shower, bath, bathroom, shower_room]
toilet: [toilet, restroom, lavatory, wc]
washroom: [washroom, washing_room, dressing_room]
closet: [closet, wardrobe, storage]
balcony: [balcony, veranda]
corridor: [corridor, hall, hallway]
entrance: [entrance, genkan, entryway]
