"""Screenshot of a map-session page, ``OUT_DIR/semantic_map.html``, with a hover shown (not run by CI).

    PYTHONPATH=src python benchmarks/html_screenshot.py OUT_DIR [--png PATH] [--hover X Y]
        [--word WORD] [--width 1280] [--height 900] [--full]

Opens the page in headless Chromium (:func:`spcomapgan.viewer.page.screenshot_page`:
``chromium`` on ``PATH`` or ``$SPCOMAPGAN_CHROMIUM``), optionally clicks ``--word`` in the word
list (its ``p(word | position)`` overlay), moves the mouse onto ``--hover X Y`` (map-frame
metres; default the centroid of region 1) and writes the PNG (default
``OUT_DIR/semantic_map_html.png``), cut to the page's content unless ``--full``. Prints the
page's and the PNG's sizes. Example (room1dk5; the README's picture):

    S=../shared/data/spcomapping_sigverse
    spcomapgan map-session $S/room1dk5 --map $S/map/room1dk5.yaml \\
        --checkpoint data/models/sngan_path/generator.pt --out /tmp/room1dk5 -q
    PYTHONPATH=src python benchmarks/html_screenshot.py /tmp/room1dk5 \\
        --png reports/sigverse/room1dk5/semantic_map_html.png
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from spcomapgan.core import io
from spcomapgan.viewer.page import HTML_NAME, screenshot_page


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir", type=Path, help="a map-session OUT_DIR holding semantic_map.html")
    ap.add_argument("--png", type=Path, help="where to write the screenshot (default OUT_DIR/semantic_map_html.png)")
    ap.add_argument("--hover", type=float, nargs=2, metavar=("X", "Y"),
                    help="map-frame point (metres) to hover (default: region 1's centroid)")
    ap.add_argument("--word", help="click this word of the list first (its p(word | position) overlay)")
    ap.add_argument("--width", type=int, default=1280, help="viewport width, CSS px (default 1280)")
    ap.add_argument("--height", type=int, default=900, help="viewport height, CSS px (default 900)")
    ap.add_argument("--full", action="store_true", help="the whole viewport, not cut to the page's content")
    args = ap.parse_args(argv)
    page = args.out_dir / HTML_NAME
    png_path = args.png or args.out_dir / "semantic_map_html.png"
    t0 = time.perf_counter()
    try:
        png = screenshot_page(page, tuple(args.hover) if args.hover else None, args.word, args.width, args.height,
                              crop=not args.full)
    except (FileNotFoundError, ValueError) as exc:
        print(f"html_screenshot: {exc}", file=sys.stderr)
        return 2
    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    io.write_bytes(png_path, png)
    print(f"{page}: {page.stat().st_size:,} bytes; screenshot {image.shape[1]}x{image.shape[0]} px, "
          f"{len(png):,} bytes -> {png_path} ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
