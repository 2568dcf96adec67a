"""``OUT_DIR/semantic_map.html`` (spcomapgan.viewer.page) and its headless-Chromium driver
(spcomapgan.viewer.headless).

Without a browser: the page is self-contained (no URL, no ``//``, no ``src=``), embeds the
session vocabulary, the pixel -> cell index, the per-cell words and the ``query --where``
answers of the map it was written from, and is byte-identical for the same map (also when
written from the saved npz). With Chromium (skipped with a message when none is found): a
screenshot is a non-blank PNG of the viewport's size; hovering a pixel shows the map's most
probable word there, its entropy and x, y; choosing a word recolours the map as
``p(word | position)`` and lists where_word's regions.

The maps: the synthetic two-room home of ``test_session_mapping.py`` mapped with the smoke
checkpoint (SpCoMapGAN, aliases so that both rooms are named), and the SIGVerse home
room1dk5 (skipped without the shared data set).
"""

from __future__ import annotations

import base64
import json
import re

import cv2
import numpy as np
import pytest
from conftest import shared_dataset
from scipy import ndimage
from test_session_mapping import (
    smoke_cfg,
    smoke_checkpoint_path,
    two_room_map,
    two_room_session,
)

from spcomapgan.core import io
from spcomapgan.core.grid import OCCUPIED
from spcomapgan.core.render import class_colours
from spcomapgan.viewer import page as viewer
from spcomapgan.viewer.headless import HeadlessPage, find_chromium
from spcomapgan.commands.map_session import map_session, write_outputs
from spcomapgan.sessions.mapping import build_semantic_map
from spcomapgan.sessions.query import where_word
from spcomapgan.sessions.semantic_map import SemanticMap
from spcomapgan.viewer.page import (
    HTML_NAME,
    READY,
    semantic_map_html,
    write_semantic_map_html,
)

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")

ALIASES = {"toilet": ["restroom"], "living_room": ["lounge"]}
LEFT, RIGHT = "restroom sink towel", "lounge sofa tv"
VIEWPORT = (1280, 900)


def cell_words(smap, xy, top):
    """The words the page shows at ``xy``: its cell's (the gate at positions, ``session.name_gate_m``,
    is ``query``'s, not the map's cells')."""
    return smap.top_words(smap.word_probs[smap.cells_at(xy)[0]].astype(np.float64), top)


def two_room_semantic_map(tmp_path_factory) -> SemanticMap:
    """The two-room home (words: LEFT in the left room, RIGHT in the right one) mapped with SpCoMapGAN."""
    from spcomapgan.completion.checkpoint import load_generator
    from spcomapgan.completion.networks import ArrayGenerator

    gen, meta = load_generator(smoke_checkpoint_path(tmp_path_factory))
    gen = ArrayGenerator(gen)
    infer, scfg = smoke_cfg()
    m = two_room_map()
    s, _, _ = two_room_session(m, left_word=LEFT, right_word=RIGHT)
    return build_semantic_map(s, m, gen, meta["class_names"], "spcomapgan", infer, dict(scfg, aliases=ALIASES), 0)


@pytest.fixture(scope="module")
def two_rooms(tmp_path_factory):
    """``(SemanticMap, OUT_DIR)``: :func:`two_room_semantic_map`, outputs written."""
    smap = two_room_semantic_map(tmp_path_factory)
    out = tmp_path_factory.mktemp("two_rooms_html")
    write_outputs(out, smap, "two rooms <test> & co")
    return smap, out


@pytest.fixture(scope="module")
def room1dk5(tmp_path_factory):
    """``(SemanticMap, OUT_DIR)`` of map-session on room1dk5 with the smoke checkpoint."""
    root = shared_dataset("spcomapping_sigverse")
    infer, scfg = smoke_cfg()
    out = tmp_path_factory.mktemp("room1dk5_html")
    map_session(root / "room1dk5", root / "map" / "room1dk5.yaml", smoke_checkpoint_path(tmp_path_factory),
                out, infer_cfg=infer, session_cfg=scfg, show_progress=False)
    return SemanticMap.load(out), out


def page_json(text: str) -> dict:
    blocks = re.findall(r'<script type="application/json" id="spco-data">(.*?)</script>', text, re.DOTALL)
    assert len(blocks) == 1
    return json.loads(blocks[0])


def b64_uints(text: str, dtype) -> np.ndarray:
    raw = base64.urlsafe_b64decode(text + "=" * (-len(text) % 4))
    return np.frombuffer(raw, dtype=np.dtype(dtype).newbyteorder("<"))


# =========================================================================== no browser


@pytest.mark.parametrize("which", ["two_rooms", "room1dk5"])
def test_page_is_self_contained(which, request):
    smap, out = request.getfixturevalue(which)
    text = (out / HTML_NAME).read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    for pattern in (r"https?:", r"//", r"\bsrc\s*=", r"\bhref\s*=", r"url\(", r"@import", r"<link", r"<img",
                    r"<iframe", r"\bfetch\(", r"XMLHttpRequest", r"file:"):
        hit = re.search(pattern, text, re.IGNORECASE)
        assert hit is None, f"external reference {pattern!r}: ...{text[max(0, hit.start() - 60):hit.end() + 60]}..."
    # two scripts (data, code), one style; the data cannot close its script early
    assert text.count("<script") == 2 and text.count("</script>") == 2 and text.count("<style>") == 1
    data = page_json(text)
    assert data["vocabulary"] == smap.vocabulary
    for w in smap.vocabulary:
        assert f'data-word="{w}"' in text
    assert (out / HTML_NAME).stat().st_size < 2_000_000


def test_page_title_is_escaped(two_rooms):
    _, out = two_rooms
    text = (out / HTML_NAME).read_text(encoding="utf-8")
    assert "<title>two rooms &lt;test&gt; &amp; co</title>" in text and "<test>" not in text
    assert page_json(text)["title"] == "two rooms <test> & co"


@pytest.mark.parametrize("which", ["two_rooms", "room1dk5"])
def test_page_embeds_the_map(which, request):
    smap, out = request.getfixturevalue(which)
    data = page_json((out / HTML_NAME).read_text(encoding="utf-8"))
    w = data["window"]
    win = (slice(w["row0"], w["row0"] + w["height"]), slice(w["col0"], w["col0"] + w["width"]))
    codes = b64_uints(data["pixels"]["codes"], data["pixels"]["dtype"]).reshape(w["height"], w["width"])
    cells = np.asarray(data["cells"]["index"])
    # the pixel -> cell index is the map's source; walls and outside keep their own codes
    src = smap.source[win]
    assert np.array_equal(np.where(codes >= 3, cells[np.maximum(codes.astype(int) - 3, 0)], -1), src)
    assert ((codes == 1) == (smap.occupancy[win] == OCCUPIED)).all()
    # per used cell: class, entropy, quantised word distribution, top words in the map's order
    V = len(smap.vocabulary)
    probs = b64_uints(data["cells"]["probs"], np.uint16).reshape(-1, V) / data["cells"]["prob_levels"]
    assert np.abs(probs - smap.word_probs[cells]).max() <= 0.5 / 65535 + 1e-7
    assert np.array_equal(data["cells"]["label"], smap.cell_labels[cells])
    assert np.allclose(data["cells"]["entropy"], smap.cell_entropy[cells], atol=5e-4)
    k = data["cells"]["top_k"]
    top = np.asarray(data["cells"]["top"]).reshape(-1, k)
    r, c = np.nonzero(src >= 0)
    pick = np.random.default_rng(0).choice(r.size, size=min(50, r.size), replace=False)
    geo = smap.map_geometry()
    xy = geo.pixel_to_world(r[pick] + w["row0"], c[pick] + w["col0"])
    expected = cell_words(smap, xy, k)
    got = top[np.searchsorted(cells, src[r[pick], c[pick]])]
    assert [[smap.vocabulary[j] for j in row] for row in got] == [[wd for wd, _ in e] for e in expected]
    # classes in semantic_map.png's colours
    rgb = class_colours(len(smap.class_names))[:, ::-1]
    assert [cl["rgb"] for cl in data["classes"]] == rgb.tolist()
    assert [cl["name"] for cl in data["classes"]] == smap.class_names
    # every word's regions are query --where's answer
    for j, word in enumerate(smap.vocabulary):
        _, chosen = where_word(out, word)
        assert [p[0] for p in data["where"][j]] == [row["region"] for row in chosen], word
    # the hearings the hover's provenance line reads: the map's place names and gates, each hearing exact
    hear = data["hearings"]
    assert hear["names"] == [smap.vocabulary[j] for j in smap.name_columns] and len(hear["xy"]) > 0
    assert hear["gates_m"] == pytest.approx(list(smap.name_gates_m) or [smap.name_gate_m] * len(hear["names"]))
    heard = np.asarray(smap.hearing_names).sum(axis=1) > 0
    assert np.array_equal(hear["xy"], np.asarray(smap.hearing_xy)[heard])
    assert np.allclose(np.asarray(hear["shares"]).sum(axis=1), 1.0)


def test_page_bytes_are_deterministic_and_written_atomically(two_rooms, tmp_path, tmp_path_factory, monkeypatch):
    smap, out = two_rooms
    title = "two rooms <test> & co"
    a, b = tmp_path / "a.html", tmp_path / "b.html"
    write_semantic_map_html(a, smap, title)
    write_semantic_map_html(b, two_room_semantic_map(tmp_path_factory), title)  # mapped again (other timings)
    assert a.read_bytes() == b.read_bytes() == (out / HTML_NAME).read_bytes()
    # the page depends only on the saved map: written again from the npz, the same bytes
    assert semantic_map_html(SemanticMap.load(out), title).encode() == a.read_bytes()
    # an interrupted write leaves the old page (and no temporary file) behind
    before = a.read_bytes()

    def fail(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(io.os, "replace", fail)
    with pytest.raises(OSError):
        write_semantic_map_html(a, smap, "another title")
    assert a.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.html", "b.html"]


def test_page_of_a_map_without_regions(tmp_path, tmp_path_factory, request):
    from spcomapgan.completion.checkpoint import load_generator
    from spcomapgan.completion.networks import ArrayGenerator

    gen, meta = load_generator(smoke_checkpoint_path(tmp_path_factory))
    gen = ArrayGenerator(gen)
    infer, scfg = smoke_cfg()
    m = two_room_map()
    s, _, _ = two_room_session(m)
    plain = build_semantic_map(s, m, gen, meta["class_names"], "spcoa", infer, dict(scfg, aliases={}), 0)
    write_outputs(tmp_path, plain, "no labels")
    data = page_json((tmp_path / HTML_NAME).read_text(encoding="utf-8"))
    assert data["regions"] == [] and data["where"] == [[] for _ in plain.vocabulary]
    assert not any(c["present"] for c in data["classes"])
    if find_chromium():  # it also draws and answers in a browser
        page = request.getfixturevalue("browser")
        page.open(tmp_path / HTML_NAME)
        page.wait_for(READY)
        rr, cc = np.nonzero(plain.source >= 0)
        assert hover(page, int(rr[0]), int(cc[0]))["words"][0] == cell_words(
            plain, plain.map_geometry().pixel_to_world(rr[:1], cc[:1]), 1)[0][0][0]
        click_word(page, plain.vocabulary[0])
        assert page.evaluate("window.spcoViewer.word()") == plain.vocabulary[0]


# =========================================================================== in Chromium


@pytest.fixture(scope="module")
def browser():
    if find_chromium() is None:
        pytest.skip("no Chromium found (chromium, chromium-browser, google-chrome, ... on PATH, or "
                    "$SPCOMAPGAN_CHROMIUM): the page's browser tests need one")
    with HeadlessPage(*VIEWPORT, timeout_s=30) as page:
        yield page


def hover(page, row: int, col: int) -> dict:
    point = page.evaluate(f"window.spcoViewer.clientPoint({row}, {col})")
    page.mouse_move(point["x"], point["y"])
    return page.evaluate("""(function () {
        var tip = document.getElementById('tip'), rows = document.querySelectorAll('#tip-words tr');
        return {hidden: tip.hidden, row: tip.getAttribute('data-row'), col: tip.getAttribute('data-col'),
                pos: (document.getElementById('tip-pos') || {}).textContent,
                entropy: (document.getElementById('tip-entropy') || {}).textContent,
                heard: (document.getElementById('tip-heard') || {getAttribute: function () { return null; }})
                    .getAttribute('data-heard'),
                heard_m: (document.getElementById('tip-heard') || {getAttribute: function () { return null; }})
                    .getAttribute('data-heard-m'),
                words: Array.prototype.map.call(rows, function (r) { return r.getAttribute('data-word'); })};
    }())""")


def assert_provenance(smap: SemanticMap, shown: dict, xy: np.ndarray) -> None:
    """The hover's line on where the answer comes from is :meth:`SemanticMap.provenance_at`'s."""
    heard, heard_m = smap.provenance_at(xy)
    assert shown["heard"] == ("heard" if heard[0] else "map"), (shown, heard, heard_m)
    assert (shown["heard_m"] == "" if np.isinf(heard_m[0]) else abs(float(shown["heard_m"]) - heard_m[0]) < 1e-4)


def click_word(page, word: str) -> None:
    box = page.evaluate(f"""(function () {{
        var r = document.querySelector('#words button[data-word="{word}"]').getBoundingClientRect();
        return [r.left + r.width / 2, r.top + r.height / 2]; }}())""")
    page.click(*box)


@pytest.mark.parametrize("which", ["two_rooms", "room1dk5"])
def test_page_in_chromium(which, request, browser):
    smap, out = request.getfixturevalue(which)
    page = browser
    page.open(out / HTML_NAME)
    page.wait_for(READY)

    png = page.screenshot()
    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and img.shape == (VIEWPORT[1], VIEWPORT[0], 3)
    assert img.std() > 20 and len(np.unique(img.reshape(-1, 3), axis=0)) > 20
    # the map is drawn in semantic_map.png's colours: each present class's colour is on screen
    bgr = class_colours(len(smap.class_names))
    counts = np.bincount(smap.labels[smap.labels >= 0].ravel(), minlength=len(smap.class_names))
    for k in np.flatnonzero(counts >= 50):
        assert (img.reshape(-1, 3) == bgr[k]).all(axis=1).any(), smap.class_names[k]

    # hovering shows the cell's words (the map's ranking), its entropy and the position
    geo = smap.map_geometry()
    rr, cc = np.nonzero(smap.source >= 0)
    rng = np.random.default_rng(1)
    for i in rng.choice(rr.size, size=4, replace=False):
        r, c = int(rr[i]), int(cc[i])
        shown = hover(page, r, c)
        xy = geo.pixel_to_world([r], [c])
        words = [w for w, _ in cell_words(smap, xy, len(shown["words"]))[0]]
        assert not shown["hidden"] and (shown["row"], shown["col"]) == (str(r), str(c))
        assert shown["words"] == words and shown["words"][0] == cell_words(smap, xy, 1)[0][0][0]
        pos = re.fullmatch(r"x (-?\d+\.\d\d) m, y (-?\d+\.\d\d) m", shown["pos"])  # 2 decimals (ties differ)
        assert pos and np.abs(np.array(pos.groups(), float) - xy[0]).max() <= 0.005 + 1e-9, (shown["pos"], xy)
        assert shown["entropy"] == f"entropy {float(smap.entropy[r, c]):.3f} nats"
        assert_provenance(smap, shown, xy)
    # at a hearing the answer is the name heard there (both maps heard some)
    hr, hc = geo.world_to_pixel(np.asarray(smap.hearing_xy)[:1])
    shown = hover(page, int(hr[0]), int(hc[0]))
    assert shown["heard"] == "heard"
    assert_provenance(smap, shown, geo.pixel_to_world(hr, hc))
    # a wall pixel next to the home: no cell, no words
    wall = np.argwhere(ndimage.binary_dilation(smap.source >= 0) & (smap.occupancy == OCCUPIED))
    wr, wc = (int(v) for v in wall[len(wall) // 2])
    shown = hover(page, wr, wc)
    assert not shown["hidden"] and shown["words"] == [] and shown.get("entropy") is None

    # choosing a word recolours the map as p(word | position) and lists where_word's regions
    r, c = int(rr[0]), int(cc[0])
    before = page.evaluate(f"window.spcoViewer.colourAt({r}, {c})")
    j = int(np.argmax(smap.word_probs[smap.source[r, c]]))  # a word likely at (r, c): a bright pixel
    word = smap.vocabulary[j]
    click_word(page, word)
    assert page.evaluate("window.spcoViewer.word()") == word
    assert page.evaluate("document.getElementById('map').getAttribute('data-word')") == word
    after = page.evaluate(f"window.spcoViewer.colourAt({r}, {c})")
    assert after != before
    used = np.unique(smap.source[smap.source >= 0])
    level = smap.word_probs[smap.source[r, c], j] / smap.word_probs[used, j].max() * 255
    viridis = cv2.applyColorMap(np.arange(256, dtype=np.uint8)[None], cv2.COLORMAP_VIRIDIS)[0, :, ::-1]
    near = viridis[max(0, int(level) - 1): int(level) + 2]
    assert (np.abs(near.astype(int) - np.asarray(after)).max(axis=1) <= 1).any(), (after, level)
    listed = page.evaluate("""Array.prototype.map.call(document.querySelectorAll('#where-regions tr'),
        function (tr) { return tr.firstChild.textContent; }).slice(1)""")
    _, chosen = where_word(out, word)
    assert listed == [str(row["region"]) for row in chosen]
    assert page.evaluate("document.getElementById('colourbar').hidden") is False
    # back to the classes
    click_word(page, "")
    assert page.evaluate("window.spcoViewer.word()") == ""
    assert page.evaluate(f"window.spcoViewer.colourAt({r}, {c})") == before


def test_screenshot_page_with_hover_and_word(two_rooms, browser):
    smap, out = two_rooms
    _, rows = smap.regions()
    word = smap.vocabulary[0]
    png = viewer.screenshot_page(out / HTML_NAME, (rows[0]["centroid_x"], rows[0]["centroid_y"]), word=word)
    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    assert img is not None and img.shape[0] <= VIEWPORT[1] and img.shape[1] <= VIEWPORT[0] and img.std() > 20
    with pytest.raises(ValueError, match="not in the vocabulary"):
        viewer.screenshot_page(out / HTML_NAME, word="no-such-word")
    with pytest.raises(FileNotFoundError):
        viewer.screenshot_page(out / "missing.html")
