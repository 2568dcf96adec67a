# Embedded default: a documented stand-in for a Places205 CNN's softmax (observations.PlaceModelFeatures).
name: place_model
n_scene_classes: 205
concentration: 20.0
confusion: 0.1
seed: 0
# what the observe stage depends on in dvc.yaml: the model is code (already a dep), no files
dep: src/spcomapgan/observe/features.py
weights_dep: src/spcomapgan/observe/features.py
