"""Pictures of grids: class-coloured maps, contact sheets with a legend (OpenCV, BGR uint8)."""

from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN

WALL_BGR = (40, 40, 40)
UNKNOWN_BGR = (205, 205, 205)
UNLABELLED_BGR = (255, 255, 255)

# Distinct, print-friendly colours (RGB), cycled when there are more classes.
_PALETTE_RGB = [
    (230, 159, 0), (86, 180, 233), (0, 158, 115), (240, 228, 66), (0, 114, 178),
    (213, 94, 0), (204, 121, 167), (153, 102, 51), (117, 112, 179), (102, 166, 30),
    (231, 41, 138), (166, 118, 29), (27, 158, 119), (217, 95, 2), (141, 160, 203),
]


def class_colours(n_classes: int) -> np.ndarray:
    """``(n_classes, 3)`` uint8 BGR colours."""
    rgb = np.array([_PALETTE_RGB[i % len(_PALETTE_RGB)] for i in range(n_classes)], np.uint8)
    return rgb[:, ::-1].copy()


def colour_map(occupancy: np.ndarray, labels: np.ndarray, n_classes: int, cell_px: int = 4) -> np.ndarray:
    """``(G*cell_px, G*cell_px, 3)`` BGR image: classes coloured, walls dark, outside grey."""
    img = np.empty(occupancy.shape + (3,), np.uint8)
    img[:] = UNLABELLED_BGR
    img[occupancy == UNKNOWN] = UNKNOWN_BGR
    img[occupancy == OCCUPIED] = WALL_BGR
    lab = (occupancy == FREE) & (labels >= 0)
    img[lab] = class_colours(n_classes)[labels[lab]]
    return cv2.resize(img, None, fx=cell_px, fy=cell_px, interpolation=cv2.INTER_NEAREST)


def legend(class_names: Sequence[str], width: int, row_px: int = 18) -> np.ndarray:
    """A legend strip ``(rows*row_px, width, 3)``: a swatch and a name per class."""
    cols = max(1, width // 150)
    rows = -(-len(class_names) // cols)
    img = np.full((rows * row_px + 6, width, 3), 255, np.uint8)
    colours = class_colours(len(class_names))
    for i, name in enumerate(class_names):
        r, c = divmod(i, cols)
        x, y = 6 + c * 150, 4 + r * row_px
        cv2.rectangle(img, (x, y), (x + 12, y + 12), tuple(int(v) for v in colours[i]), -1)
        cv2.putText(img, str(name), (x + 18, y + 11), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    return img


def caption(image: np.ndarray, text: str, height: int = 16) -> np.ndarray:
    """``image`` with a white caption bar above it."""
    bar = np.full((height, image.shape[1], 3), 255, np.uint8)
    cv2.putText(bar, text[: max(1, image.shape[1] // 7)], (2, height - 4), cv2.FONT_HERSHEY_SIMPLEX, 0.35,
                (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([bar, image])


def contact_sheet(tiles: Sequence[np.ndarray], columns: int, pad: int = 4) -> np.ndarray:
    """Tiles of equal size laid out in a grid with white padding."""
    if not tiles:
        raise ValueError("contact_sheet needs at least one tile")
    h, w = tiles[0].shape[:2]
    rows = -(-len(tiles) // columns)
    sheet = np.full((rows * (h + pad) + pad, columns * (w + pad) + pad, 3), 255, np.uint8)
    for i, tile in enumerate(tiles):
        r, c = divmod(i, columns)
        sheet[pad + r * (h + pad): pad + r * (h + pad) + h, pad + c * (w + pad): pad + c * (w + pad) + w] = tile
    return sheet


def with_legend(sheet: np.ndarray, class_names: Sequence[str]) -> np.ndarray:
    return np.vstack([sheet, legend(class_names, sheet.shape[1])])
