# Real Places205 AlexNet outputs recorded in the SIGVerse homes (Ft.csv rows where a place name was said).
name: bank
root: ../shared/data/spcomapping_sigverse
homes: null
place_names: null
max_distance: 0.5
class_to_place: {living_room: living, kitchen: kitchen, bedroom: bedroom, bathroom: shower, toilet: toilet,
                 washroom: washroom, entrance: entrance, corridor: corridor, closet: closet, balcony: null}
# what the observe stage depends on in dvc.yaml (changing these files reruns it)
dep: ${.root}
weights_dep: ${.root}
