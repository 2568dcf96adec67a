import cv2
import numpy as np
import pytest
import torch
from conftest import SHARED_DATA

from spcomapgan.observe.features import CnnFeatures
from spcomapgan.observe.scene_cnn import (
    IMAGENET_MEAN,
    IMAGENET_STD,
    AlexNet,
    build_scene_cnn,
    classify,
    load_scene_cnn,
    preprocess,
    read_state_dict,
)


def _images(n=3, seed=0):
    rng = np.random.default_rng(seed)
    return [rng.integers(0, 256, (60 + 7 * i, 80 - 5 * i, 3), dtype=np.uint8) for i in range(n)]


def _logits(model, images):
    with torch.no_grad():
        return model.eval()(torch.from_numpy(np.stack([preprocess(im) for im in images])))


@pytest.fixture(scope="module")
def resnet_file(tmp_path_factory):
    torch.manual_seed(0)
    model = build_scene_cnn("resnet18", 7)
    for m in model.modules():  # non-trivial batch-norm statistics, so that they must load too
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.1, 0.1)
            m.running_var.uniform_(0.5, 1.5)
    path = tmp_path_factory.mktemp("w") / "resnet18_places.pth.tar"
    sd = {"module." + k: v for k, v in model.state_dict().items()}
    torch.save({"epoch": 1, "arch": "resnet18", "state_dict": sd}, path)
    return model.eval(), path


def test_resnet18_round_trip(resnet_file):
    model, path = resnet_file
    keys = set(read_state_dict(path))
    assert {"conv1.weight", "layer1.0.conv1.weight", "layer4.1.bn2.running_var", "fc.weight"} <= keys
    assert "layer2.0.downsample.0.weight" in keys
    loaded = load_scene_cnn("resnet18", path)
    assert not loaded.training and loaded.fc.out_features == 7
    ims = _images()
    torch.testing.assert_close(_logits(loaded, ims), _logits(model, ims))
    p = classify(loaded, ims)
    assert p.shape == (3, 7) and (p >= 0).all()
    np.testing.assert_allclose(p.sum(1), 1.0, atol=1e-9)
    np.testing.assert_allclose(p, torch.softmax(_logits(model, ims).double(), 1).numpy(), atol=1e-6)


def test_alexnet_round_trip(tmp_path):
    torch.manual_seed(1)
    model = AlexNet(5, hidden=64).eval()
    path = tmp_path / "alexnet.pth"
    torch.save(model.state_dict(), path)  # bare state dict, no prefix
    loaded = load_scene_cnn("alexnet", path, n_classes=5)
    assert {"features.0.weight", "features.10.bias", "classifier.1.weight", "classifier.6.weight"} <= set(
        loaded.state_dict())
    ims = _images(2)
    torch.testing.assert_close(_logits(loaded, ims), _logits(model, ims))
    # Caffe-style widths with grouped convolutions are read from the weights
    caffe = AlexNet(4, widths=(96, 256, 384, 384, 256), groups=(1, 2, 1, 2, 2), hidden=32)
    torch.save({"state_dict": {"module." + k: v for k, v in caffe.state_dict().items()}}, tmp_path / "c.pth.tar")
    c2 = load_scene_cnn("alexnet", tmp_path / "c.pth.tar")
    assert c2.features[3].groups == 2 and c2.features[0].out_channels == 96
    torch.testing.assert_close(_logits(c2, ims), _logits(caffe.eval(), ims))


def test_load_errors(tmp_path, resnet_file):
    _, path = resnet_file
    with pytest.raises(ValueError, match="n_classes"):
        load_scene_cnn("resnet18", path, n_classes=365)
    with pytest.raises(ValueError, match="arch"):
        load_scene_cnn("vgg16", path)
    with pytest.raises(ValueError, match="AlexNet|classifier"):
        load_scene_cnn("alexnet", path)
    sd = read_state_dict(path)
    del sd["layer3.1.conv2.weight"]
    sd["extra.weight"] = torch.zeros(1)
    torch.save(sd, tmp_path / "broken.pth")
    with pytest.raises(ValueError, match=r"missing keys.*layer3\.1\.conv2\.weight.*unexpected keys.*extra"):
        load_scene_cnn("resnet18", tmp_path / "broken.pth")
    sd = read_state_dict(path)
    sd["layer1.0.conv1.weight"] = torch.zeros(64, 64, 1, 1)
    torch.save(sd, tmp_path / "shape.pth")
    with pytest.raises(ValueError, match="shape mismatches.*layer1.0.conv1.weight"):
        load_scene_cnn("resnet18", tmp_path / "shape.pth")
    with pytest.raises(FileNotFoundError, match="weights_path"):
        load_scene_cnn("resnet18", tmp_path / "none.pth")
    (tmp_path / "junk.pth").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="weights_path"):
        load_scene_cnn("resnet18", tmp_path / "junk.pth")


def test_preprocess():
    bgr = (10, 120, 250)
    img = np.zeros((300, 500, 3), np.uint8)
    img[:] = bgr
    x = preprocess(img)
    assert x.shape == (3, 224, 224) and x.dtype == np.float32
    for ch, v in enumerate(bgr[::-1]):  # RGB order after conversion
        np.testing.assert_allclose(x[ch], (v / 255 - IMAGENET_MEAN[ch]) / IMAGENET_STD[ch], rtol=1e-5)
    # centre crop of the resized image
    img = np.zeros((256, 512, 3), np.uint8)
    img[:, 256:] = 255
    x = preprocess(img)
    assert x[0, 0, 0] < 0 and x[0, 0, -1] > 0 and x[0, 0, 111] < 0 and x[0, 0, 112] > 0
    assert preprocess(np.zeros((50, 40), np.uint8)).shape == (3, 224, 224)  # grey accepted
    with pytest.raises(ValueError, match="uint8"):
        preprocess(np.zeros((50, 40, 3), np.float32))
    with pytest.raises(ValueError, match="images"):
        preprocess(np.zeros((50, 40, 2), np.uint8))


def test_classify_real_images(resnet_file, tmp_path):
    folder = SHARED_DATA / "spcomapping_sigverse" / "room1dk5" / "img_0"
    if not folder.is_dir():
        pytest.skip(f"real data set 'spcomapping_sigverse' not found at {folder.parent.parent} "
                    "(only present on the maintainers' machines)")
    files = sorted(folder.glob("*.jpg"))[:3]
    assert files
    model, _ = resnet_file
    p = classify(model, files, batch_size=2)
    assert p.shape == (len(files), 7)
    np.testing.assert_allclose(p.sum(1), 1.0, atol=1e-9)
    np.testing.assert_allclose(classify(model, [cv2.imread(str(f)) for f in files]), p, atol=1e-12)
    with pytest.raises(ValueError, match="cannot read"):
        classify(model, [tmp_path / "missing.jpg"])


def test_cnn_features(resnet_file, tmp_path):
    model, path = resnet_file
    for cat, seed in (("kitchen", 0), ("bed_room", 1)):
        (tmp_path / cat).mkdir()
        for i, im in enumerate(_images(2, seed)):
            cv2.imwrite(str(tmp_path / cat / f"{i}.png"), im)
    feats = CnnFeatures(tmp_path, ["kitchen", "bedroom", "toilet"], weights=path,
                        class_to_folder={"bedroom": "bed_room"})
    f = feats.sample(np.array([0, 1, 1, 0, 1]), np.random.default_rng(0))
    assert f.shape == (5, 7)
    np.testing.assert_allclose(f.sum(1), 1.0, atol=1e-9)
    assert len(feats.cache) <= 4
    expected = classify(model, [tmp_path / "kitchen" / "0.png", tmp_path / "kitchen" / "1.png"])
    assert any(np.allclose(f[0], e) for e in expected)
    with pytest.raises(ValueError, match="'toilet'"):
        feats.sample(np.array([2]), 0)
