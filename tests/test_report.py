"""knotc report / gallery: self-contained pages, what they mark, determinism, a real browser.

The pages are built once per module (a report takes seconds: drawings, IR, backends):
the overhand compiles to IR (grasp points) and for the hand; two half hitches (rope and
rod)'s IR is refused (topological diagrams and the refusal). The browser test runs Debian's
chromium headless and skips when it is not installed.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotlang.cli import main
from knotlang.recipe import check_text
from knotlang.recipe.checker import CheckedStep

ROOT = Path(__file__).resolve().parent.parent
RECIPES = ROOT / "recipes"


def run_cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def checked(name: str):
    path = RECIPES / f"{name}.knot"
    rep = check_text(path.read_text(encoding="utf-8"), str(path))
    assert rep.ok
    return rep.recipes[0]


@pytest.fixture(scope="module")
def pages(tmp_path_factory) -> dict[str, tuple[str, dict]]:
    """name -> (html, --json summary) for the overhand and two half hitches (all backends)."""
    d = tmp_path_factory.mktemp("pages")
    out = {}
    for name, extra in (("overhand", ()), ("two-half-hitches", ())):
        target = d / f"{name}.html"
        code, stdout, stderr = run_cli("report", str(RECIPES / f"{name}.knot"), "-o", str(target), "--json", *extra)
        assert code == 0, stderr
        assert "\r" not in stderr  # no progress display when stderr is not a terminal
        out[name] = (target.read_text(encoding="utf-8"), json.loads(stdout))
    return out


def svg_blocks(html: str) -> list[str]:
    return re.findall(r"<svg\b.*?</svg>", html, flags=re.S)


def figures(html: str) -> list[str]:
    return re.findall(r'<figure class="step[^"]*".*?</figure>', html, flags=re.S)


# --------------------------------------------------------------------------
# structure
# --------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["overhand", "two-half-hitches"])
def test_one_diagram_per_step_and_the_final_state(pages, name):
    html, summary = pages[name]
    n = len(checked(name).steps)
    assert summary["recipe"]["steps"] == n
    figs = figures(html)
    assert len(figs) == n + 1
    for fig in figs:  # each figure holds exactly one diagram
        assert len(re.findall(r'<svg class="diagram"', fig)) == 1
    assert len(re.findall(r'<svg class="diagram"', html)) == n + 1
    assert 'id="final"' in figs[-1]


@pytest.mark.parametrize("name", ["overhand", "two-half-hitches"])
def test_every_svg_is_well_formed_xml(pages, name):
    html, _ = pages[name]
    blocks = svg_blocks(html)
    assert len(blocks) >= len(checked(name).steps) + 2  # diagrams + graph (+ plots)
    for b in blocks:
        ET.fromstring(b)


@pytest.mark.parametrize("name", ["overhand", "two-half-hitches"])
def test_page_is_self_contained(pages, name):
    html, _ = pages[name]
    low = html.lower()
    for bad in ("<script", "<link", "<img", "<iframe", "<object", "@import", "url(", "javascript:"):
        assert bad not in low, bad
    urls = set(re.findall(r"https?://[^\s\"'<>]+", html))
    assert urls <= {"http://www.w3.org/2000/svg"}, urls
    for ref in re.findall(r'(?:href|src)="([^"]*)"', html):
        assert ref.startswith("#"), ref  # in-page anchors only


def test_grasp_markers_match_the_ir(pages):
    from knotlang.ir.lower import lower

    html, summary = pages["overhand"]
    c = checked("overhand")
    doc = lower(c, str(RECIPES / "overhand.knot"), (RECIPES / "overhand.knot").read_text())
    moves = [s for s in doc.steps if s.kind == "move"]
    figs = figures(html)
    assert summary["recipe"]["ir"]["ok"]
    total = 0
    for fig, step in zip(figs, moves):
        carry = sum(g.role == "carry" for g in step.action.grasps)
        hold = sum(g.role == "hold" for g in step.action.grasps)
        assert fig.count('class="grasp carry"') == carry
        assert fig.count('class="grasp hold"') == hold
        total += carry + hold
        assert fig.count('class="move-arrow"') + fig.count('class="move-loop"') == 1
    assert total >= len(moves)
    # the final state shows the tightening: pulled segments, no grasp
    t = summary["recipe"]["tightening"]
    assert t == "complete"
    assert figs[-1].count('class="tighten pull"') == 2 and 'class="grasp' not in figs[-1]


def test_without_ir_the_refusal_is_shown_and_no_grasps(pages):
    html, summary = pages["two-half-hitches"]
    assert not summary["recipe"]["ir"]["ok"]
    code = summary["recipe"]["ir"]["diagnostics"][0]["code"]
    line = summary["recipe"]["ir"]["diagnostics"][0]["line"]
    assert code.startswith("I")
    assert re.search(rf"recipes/two-half-hitches\.knot:{line}:\d+: error\[{code}\]", html)
    assert 'class="grasp' not in html
    assert all(b["status"] == "no-ir" for b in summary["recipe"]["backends"].values())
    assert f'<span class="ln mark" id="L{line}">' in html  # the refused step's line stands out
    # every step still has its move drawn
    for fig in figures(html)[:-1]:
        assert fig.count('class="move-arrow"') + fig.count('class="move-loop"') + fig.count('class="ring"') >= 1


def test_partial_tightening_marks_pulled_and_held_segments():
    """The slipknot (Wakamatsu §5): pull the bow and the tail, hold the standing end."""
    from knotlang.report.analysis import draw
    from knotlang.report.diagram import Marks, diagram_svg
    from knotlang.tighten import tighten

    final = checked("slipknot").final
    t = tighten(final)
    assert t.kind == "partial" and t.hold
    svg = diagram_svg(draw(final), Marks(pulled=list(t.pull), held=list(t.hold)))
    ET.fromstring(svg)
    assert svg.count('class="tighten pull"') == len(t.pull)
    assert svg.count('class="tighten hold"') == len(t.hold)
    assert svg.count('class="halo"') == len(t.pull) + len(t.hold)


def test_backend_panels_show_plots_or_the_refusal(pages):
    html, summary = pages["overhand"]
    backends = summary["recipe"]["backends"]
    assert set(backends) == {"scara", "dual-arm", "hand"}
    for name, b in backends.items():
        panel = re.search(rf'<div class="backend" id="backend-{name}">.*?</div>(?=<div class="backend"|</section>)',
                          html, flags=re.S).group(0)
        if b["status"] == "compiled":
            plots = re.findall(r'<svg xmlns="http://www.w3.org/2000/svg" class="plot"', panel)
            assert len(plots) >= 2  # positions and velocities
            assert "<polyline" in panel
        else:
            assert b["status"] == "refused"
            d = b["diagnostics"][0]
            assert f"error[{d['code']}]" in panel
            assert 'class="plot"' not in panel
    assert backends["hand"]["status"] == "compiled"


def test_metadata_and_source(pages):
    html, summary = pages["overhand"]
    assert "<h1>Overhand knot</h1>" in html
    for text in ("thumb knot", "#514", "Wakamatsu et al. 2006"):
        assert text in html
    assert '<span class="kw">knot</span>' in html  # highlighted source
    assert summary["recipe"]["closure"]["over"] == "3_1"
    assert "3_1" in re.search(r'<section id="closure">.*?</section>', html, flags=re.S).group(0)


def test_graph_excerpt_highlights_the_path(pages):
    html, _ = pages["two-half-hitches"]
    c = checked("two-half-hitches")
    graph = re.search(r'<svg xmlns="http://www.w3.org/2000/svg" class="graph".*?</svg>', html, flags=re.S).group(0)
    assert graph.count('class="node path"') == len(c.steps) + 1
    assert len(re.findall(r"<title>step \d+: ", graph)) == len(c.steps)


# --------------------------------------------------------------------------
# pieces
# --------------------------------------------------------------------------

def test_graph_excerpt_is_the_path_and_its_neighbours():
    from knotlang.report.graph_excerpt import MAX_NEIGHBOURS, excerpt

    c = checked("slipknot")
    path = [c.start] + [s.after for s in c.steps]
    ex = excerpt(path, [s.move.op for s in c.steps])
    states = {n.state for n in ex.nodes if n.state is not None}
    want = set(path)
    for s in path:
        results = list(dict.fromkeys(m.result for m in s.moves(uncrossing=True, arrange=True)))
        shown = [r for r in results if r in states]
        assert len(shown) >= min(len(results), MAX_NEIGHBOURS)
        want.update(shown)
    assert states == want
    keys = {n.state: n.key for n in ex.nodes if n.state is not None}
    on_path = {(min(keys[a], keys[b]), max(keys[a], keys[b])) for a, b in zip(path, path[1:])}
    assert {(e.a, e.b) for e in ex.edges if e.path_step is not None} == on_path


def test_step_marks_of_an_end_move():
    from knotlang.report.analysis import step_marks

    c = checked("overhand")
    m = step_marks(c.steps[1])  # move r.E_r over A.over -> A
    assert m.moved == ["S2"] and m.crossed == ["S1"]
    assert m.arrow[0] == ("S2", 1.0) and m.arrow[1][0] == "S1" and m.arrow[2] == "over"
    m = step_marks(c.steps[2])  # permute r.E_r under B.under -> A
    assert m.arrow[2] == "under"


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_marks_land_on_the_drawn_rope(data):
    """For any move of a projected rope shape, every mark names a drawn segment or crossing,
    and the overlay shares render_svg's pixel frame (the E_l dot sits on the drawn end)."""
    from strategies import projected_states

    from knotlang.report.analysis import draw, step_marks
    from knotlang.report.diagram import Frame, diagram_svg

    state = data.draw(projected_states(max_points=12).filter(lambda s: 1 <= s.n_crossings <= 6))
    moves = state.moves(uncrossing=True, arrange=True, crossing=True)
    mv = data.draw(st.sampled_from(moves))
    marks = step_marks(CheckedStep(None, mv, state, mv.result))
    lay = draw(state)
    fr = Frame(lay)
    for name in marks.moved + marks.crossed:
        assert fr.polyline(name) is not None, name
    for n in marks.rings:
        assert fr.crossing(n) is not None
    svg = diagram_svg(lay, marks)
    root = ET.fromstring(svg)
    ns = "{http://www.w3.org/2000/svg}"
    halos = [p for p in root.iter(f"{ns}path") if p.get("class") == "halo"]
    assert len(halos) == len(marks.moved) + len(marks.crossed)
    dot = next(c for c in root.iter(f"{ns}circle") if c.get("class") is None)
    e_l = fr.to_px(lay.components[0].points[0])[0]
    assert abs(float(dot.get("cx")) - e_l[0]) < 0.11 and abs(float(dot.get("cy")) - e_l[1]) < 0.11


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=1, max_size=3000),
       st.integers(1, 400))
def test_reduced_series_keeps_every_extreme(ys, columns):
    from knotlang.report.svgplot import reduce_columns

    y = np.array(ys)
    x = np.linspace(0.0, 1.0, len(y))
    rx, ry = reduce_columns(x, y, 0.0, 1.0, columns)
    assert len(rx) <= max(len(x), 2 * columns + 2)
    assert ry.max() == y.max() and ry.min() == y.min()
    assert np.all(np.diff(rx) >= 0) and rx[0] == x[0] and rx[-1] == x[-1]
    # every pixel column keeps its own min and max
    col = np.clip((x * columns).astype(int), 0, columns - 1)
    rcol = np.clip((rx * columns).astype(int), 0, columns - 1)
    for k in np.unique(col)[:50]:
        assert ry[rcol == k].max() == y[col == k].max() and ry[rcol == k].min() == y[col == k].min()


@settings(max_examples=100, deadline=None)
@given(st.floats(-1e4, 1e4), st.floats(1e-6, 1e4))
def test_ticks_are_round_and_cover_the_range(lo, span):
    from knotlang.report.svgplot import nice_ticks

    hi = lo + span
    t = nice_ticks(lo, hi)
    assert 2 <= len(t) <= 12
    step = t[1] - t[0]
    mant = step / 10 ** np.floor(np.log10(step))
    assert any(abs(mant - m) < 1e-4 for m in (1, 2, 2.5, 5, 10))
    assert t[0] >= lo - 1e-6 * step and t[0] - step < lo  # (render drops a tick a hair outside)
    assert t[-1] <= hi + step * 1e-6 and t[-1] + step > hi - step * 1e-6


def test_highlight_keeps_the_text():
    from knotlang.report.highlight import highlight

    text = (RECIPES / "square.knot").read_text(encoding="utf-8")
    html = highlight(text, frozenset({3}))
    plain = re.sub(r'<span class="no">\s*\d+</span> ', "", html)
    plain = re.sub(r"<[^>]+>", "", plain)
    import html as h

    assert h.unescape(plain) == "".join(text.rstrip("\n").split("\n"))
    assert '<span class="kn">3_1#3_1' in html or "#" not in text  # a knot sum is not a comment
    assert html.count('class="ln mark"') == 1


def test_progress_only_when_asked():
    from knotlang.report.progress import Progress

    buf = io.StringIO()
    p = Progress(stream=buf)  # a StringIO is not a terminal
    p("working")
    p.done()
    assert buf.getvalue() == ""
    p = Progress(enabled=True, stream=buf)
    p("step 1")
    p.done()
    assert "step 1" in buf.getvalue() and buf.getvalue().endswith("\r\x1b[K")


# --------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------

BAD = """knot bad "Bad" {
  steps {
    move r.E_r over r.S7
  }
}
"""


def test_bad_recipe_is_located_and_nothing_is_written(tmp_path):
    src = tmp_path / "bad.knot"
    src.write_text(BAD)
    out = tmp_path / "bad.html"
    code, stdout, stderr = run_cli("report", str(src), "-o", str(out))
    assert code == 1 and not out.exists()
    assert re.search(rf"{re.escape(str(src))}:3:\d+: error\[K\d+\]", stderr)
    assert "Traceback" not in stderr
    code, stdout, _ = run_cli("report", str(src), "-o", str(out), "--json")
    got = json.loads(stdout)
    assert code == 1 and got["ok"] is False and got["diagnostics"][0]["line"] == 3 and got["files"] == []


def test_usage_errors_exit_2(tmp_path):
    with pytest.raises(SystemExit) as e:
        run_cli("report", str(RECIPES / "overhand.knot"), "-o", "-", "--json")
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        run_cli("report", str(RECIPES / "overhand.knot"), "-o", str(tmp_path / "x.html"), "--backend", "nope")
    assert e.value.code == 2
    code, _, stderr = run_cli("report", str(tmp_path / "missing.knot"), "-o", str(tmp_path / "x.html"))
    assert code == 2 and "cannot read" in stderr
    with pytest.raises(SystemExit) as e:
        run_cli("gallery", str(tmp_path / "nowhere"), "-o", str(tmp_path / "site"))
    assert e.value.code == 2


def test_gallery_and_determinism(tmp_path):
    src = tmp_path / "recipes"
    src.mkdir()
    for name in ("figure-eight", "two-half-hitches"):
        shutil.copy(RECIPES / f"{name}.knot", src)
    (src / "broken.knot").write_text(BAD)
    site = tmp_path / "site"
    code, stdout, stderr = run_cli("gallery", str(src), "-o", str(site), "--json")
    got = json.loads(stdout)
    assert code == 1 and got["ok"] is False and got["errors"] == 1
    names = sorted(p.name for p in site.iterdir())
    assert names == ["figure-eight.html", "index.html", "two-half-hitches.html"]
    assert sorted(got["files"]) == sorted(str(site / n) for n in names)
    status = {r["file"].rsplit("/", 1)[-1]: r for r in got["recipes"]}
    assert status["broken.knot"]["status"] == "error" and status["broken.knot"]["page"] is None
    assert "error[K" in status["broken.knot"]["errors"][0]
    assert status["figure-eight.knot"]["closure"]["over"] == "4_1" and status["figure-eight.knot"]["ir"]["ok"]
    assert status["two-half-hitches.knot"]["closure"]["text"] == "2-component link"
    index = (site / "index.html").read_text(encoding="utf-8")
    assert index.count('<article class="card') == 3
    assert index.count('<svg class="thumb"') == 2
    for page in ("figure-eight.html", "two-half-hitches.html"):
        assert f'href="{page}"' in index
        assert 'href="index.html"' in (site / page).read_text(encoding="utf-8")
    for b in svg_blocks(index):
        ET.fromstring(b)
    for chip in ("scara: refuses", "hand: compiles", "dual-arm: refuses", "backends: none (no IR)"):
        assert chip in index
    first = {n: (site / n).read_bytes() for n in names}
    # again under another hash seed, with two workers, to a fresh directory: the same bytes;
    # without --json the summary and the bad file's located errors go to stderr
    site2 = tmp_path / "site2"
    env = dict(os.environ, PYTHONHASHSEED="12345")
    r = subprocess.run([sys.executable, "-m", "knotlang", "gallery", str(src), "-o", str(site2), "--jobs", "2"],
                       env=env, capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 1 and r.stdout == "" and "broken.knot:3:" in r.stderr and "\r" not in r.stderr
    assert {n: (site2 / n).read_bytes() for n in names} == first
    assert not [p for p in site2.iterdir() if p.name.startswith(".")]  # no temp files left


# --------------------------------------------------------------------------
# a real browser
# --------------------------------------------------------------------------

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ROPE = np.array([0x1D, 0x4E, 0x89])  # knotlang.draw.svg's first rope colour


def read_png(data: bytes) -> np.ndarray:
    """8-bit RGB / RGBA non-interlaced PNG (what chromium writes) -> (h, w, c) uint8."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, ihdr = 8, [], None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
    w, h, depth, ctype, _, _, interlace = ihdr
    assert depth == 8 and ctype in (2, 6) and not interlace, ihdr
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = w * bpp
    out = np.zeros((h, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int64)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int64)
        if f == 0:
            cur = line
        elif f == 1:
            cur = np.cumsum(line.reshape(w, bpp), axis=0).reshape(-1) & 255
        elif f == 2:
            cur = (line + prev) & 255
        else:
            cur = np.array(_unfilter(line.tolist(), prev.tolist(), bpp, f), dtype=np.int64)
        out[y] = cur
        prev = cur
    return out.reshape(h, w, bpp)


def _unfilter(line: list[int], up: list[int], bpp: int, f: int) -> list[int]:
    cur = [0] * len(line)
    for i, x in enumerate(line):
        a = cur[i - bpp] if i >= bpp else 0
        b = up[i]
        if f == 3:
            cur[i] = (x + ((a + b) >> 1)) & 255
            continue
        c = up[i - bpp] if i >= bpp else 0
        p = a + b - c
        pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
        cur[i] = (x + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    return cur


def chromium_shot(page: Path, png: Path, size: str = "1280,2200") -> str:
    """Load ``page`` in headless chromium, screenshot it, return chromium's log (stderr)."""
    with tempfile.TemporaryDirectory(prefix="knotc-chromium-") as profile:
        r = subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0", "--hide-scrollbars",
             f"--window-size={size}", f"--screenshot={png}", page.as_uri()],
            capture_output=True, text=True, timeout=120)
    assert png.exists(), r.stderr[-2000:]
    return r.stderr


def console_messages(log: str) -> list[str]:
    return [line for line in log.splitlines() if ":CONSOLE" in line]


def rope_pixels(img: np.ndarray) -> np.ndarray:
    return np.all(np.abs(img[:, :, :3].astype(int) - ROPE) <= 12, axis=2)


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium): "
                                              "the browser test needs a real headless browser")
def test_page_in_headless_chromium(pages, tmp_path):
    html, _ = pages["overhand"]
    page = tmp_path / "overhand.html"
    page.write_text(html, encoding="utf-8")
    # the harness sees console errors: a page that makes one is caught
    probe = tmp_path / "probe.html"
    probe.write_text("<!DOCTYPE html><p>probe</p><script>console.error('probe-error')</script>")
    assert any("probe-error" in m for m in console_messages(chromium_shot(probe, tmp_path / "probe.png", "400,300")))

    log = chromium_shot(page, tmp_path / "shot.png")
    assert console_messages(log) == []
    img = read_png((tmp_path / "shot.png").read_bytes())
    assert img.shape[0] == 2200 and img.shape[1] == 1280
    rope = rope_pixels(img)
    rows = np.flatnonzero(rope.sum(axis=1) > 3)
    assert rope.sum() > 4000, rope.sum()  # strokes of several diagrams, not a few letters of text
    y0, y1 = rows.min(), rows.max()
    cols = np.flatnonzero(rope[y0:y1 + 1].sum(axis=0) > 3)
    region = img[y0:y1 + 1, cols.min():cols.max() + 1, :3].astype(float)
    assert region.std() > 25, region.std()  # drawn, not blank
    # the diagrams' marks render too: the amber halo of a moved strand and a grasp
    amber = np.all(np.abs(img[:, :, :3].astype(int) - np.array([255, 211, 115])) <= 20, axis=2)
    assert amber.sum() > 300, amber.sum()
    # control: the same page without its SVG shows (almost) no rope colour
    bare = tmp_path / "bare.html"
    bare.write_text(re.sub(r"<svg\b.*?</svg>", "", html, flags=re.S), encoding="utf-8")
    chromium_shot(bare, tmp_path / "bare.png")
    assert rope_pixels(read_png((tmp_path / "bare.png").read_bytes())).sum() < rope.sum() / 10
