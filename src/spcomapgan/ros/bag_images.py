"""The image path of ``import-bag``: bag images -> scene-CNN features (docs/method.md#image-features).

Imported only when ``--image-topic`` is given (it loads torch). :func:`scene_cnn` loads the
weights of ``--scene-cnn`` (:func:`spcomapgan.observe.scene_cnn.load_scene_cnn`);
:func:`image_features` reads a bag's image topic a second time and classifies only the kept
messages, in batches, so memory holds one batch of images at a time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from spcomapgan.observe.scene_cnn import classify, load_scene_cnn, read_state_dict
from spcomapgan.ros.bag_messages import decode_image, open_bag, stamp_of


def scene_cnn(weights: Path, arch: str = "auto"):
    """``(arch, model in eval mode, number of classes K)`` of a weights file.

    ``arch`` ``auto``: ``resnet18`` when the state dict has ``fc.weight``, ``alexnet`` when it has
    ``classifier.6.weight``.
    """
    if arch == "auto":
        keys = read_state_dict(weights)
        arch = "resnet18" if "fc.weight" in keys else "alexnet" if "classifier.6.weight" in keys else None
        if arch is None:
            raise ValueError(f"--scene-cnn {weights}: neither a ResNet-18 (fc.weight) nor an AlexNet "
                             "(classifier.6.weight) state dict; see spcomapgan.observe.scene_cnn")
    model = load_scene_cnn(arch, weights)
    n_classes = model.fc.out_features if arch == "resnet18" else model.classifier[-1].out_features
    return arch, model, int(n_classes)


def image_features(bag: Path, topic_type: tuple[str, str], wanted: np.ndarray, model, n_classes: int, *,
                   use_header: bool, batch_size: int, desc: str, start: int, show_progress: bool) -> np.ndarray:
    """The softmax ``(len(wanted), n_classes)`` float64 of the image messages ``wanted``.

    ``wanted``: 0-based indices of messages on ``topic_type = (topic, message type)`` in arrival
    order; row i of the result belongs to ``wanted[i]``. ``use_header``/``start``: for the stamps
    that errors name.
    """
    out = np.zeros((len(wanted), n_classes))
    slot = {int(m): i for i, m in enumerate(wanted)}
    if not slot:
        return out
    topic, msgtype = topic_type
    reader = open_bag(bag)
    batch: list[tuple[int, np.ndarray]] = []

    def flush():
        if batch:
            out[[i for i, _ in batch]] = classify(model, [im for _, im in batch], batch_size=batch_size)
            batch.clear()

    try:
        conns = [c for c in reader.connections if c.topic == topic]
        with tqdm(total=sum(c.msgcount for c in conns), desc=desc, unit="msg", disable=not show_progress) as bar:
            for index, (conn, logtime, raw) in enumerate(reader.messages(connections=conns)):
                bar.update(1)
                if index not in slot:
                    continue
                msg = reader.deserialize(raw, conn.msgtype)
                stamp = stamp_of(msg, logtime, use_header)
                batch.append((slot[index], decode_image(msg, msgtype, bag, topic, stamp, start)))
                if len(batch) >= batch_size:
                    flush()
        flush()
    finally:
        reader.close()
    return out
