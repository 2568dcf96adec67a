# A labelled image folder (root/<category>/*.jpg) classified by a local scene CNN (no download).
name: cnn
image_root: ???
weights: ???
arch: resnet18
class_to_folder: null
n_classes: null
batch_size: 16
# what the observe stage depends on in dvc.yaml (changing these files reruns it)
dep: ${.image_root}
weights_dep: ${.weights}
