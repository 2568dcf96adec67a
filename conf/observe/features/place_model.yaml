# Embedded default: a documented stand-in for a Places205 CNN's softmax (observations.PlaceModelFeatures).
name: place_model
n_scene_classes: 205
concentration: 20.0
confusion: 0.1
seed: 0
