"""`subdiv demo`: every figure and table is written, images are real, nothing partial on failure."""

import io
import os
import re

import numpy as np
import pytest

from subdiv.errors import FormatError
from subdiv.progress import Progress
from subdiv.report import Document
from subdiv.report import demo as demo_mod

FIGURES = ["seed000_figure1", "seed000_figure2", "seed000_figure3", "seed000_figure4", "curvature",
           "curvature_combs", "regions_tan", "seed001_figure1", "seed001_figure2"]
TABLES = ["Continuity proofs", "Polynomial generation / reproduction", "Parameter regions",
          "Shape-preservation checks", "The bounds", "Probe:", "Closeness", "Conic Table 1",
          "Conic reproduction"]


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    from conftest import run_cli

    out = tmp_path_factory.mktemp("demo") / "demo-output"
    r = run_cli("demo", "-o", out)
    return out, r


def test_demo_runs_and_reports(demo_dir):
    out, r = demo_dir
    assert r.returncode == 0, r.stderr
    assert re.match(r"wrote \d+ files to .*demo-output \(\d+ figures as PNG\+SVG, report.md, report.html\)", r.stdout)
    assert r.stderr == ""  # piped: no progress bar


@pytest.mark.parametrize("stem", FIGURES)
def test_figures_are_real_images(demo_dir, stem):
    import matplotlib.image as mpimg

    out, _ = demo_dir
    png, svg = out / f"{stem}.png", out / f"{stem}.svg"
    assert png.stat().st_size > 20_000
    img = mpimg.imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 300
    rgb = img[..., :3]
    ink = np.mean(rgb.min(axis=2) < 0.9)  # pixels that are not (near) white
    assert 0.01 < ink < 0.9, f"{stem}: {ink:.3f} of the pixels are drawn"
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text and len(text) > 20_000


def test_report_has_every_table_and_working_links(demo_dir):
    out, _ = demo_dir
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    for caption in TABLES:
        assert caption in md, caption
        assert caption in html, caption
    assert "Not available" not in md
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert set(f"{s}.png" for s in FIGURES) <= set(links)
    assert all((out / link).is_file() for link in links)
    # self-contained HTML: every image is embedded, none is fetched
    srcs = re.findall(r'<img [^>]*src="([^"]+)"', html)
    assert len(srcs) == len(links) and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert html.count("<table>") == len(re.findall(r"^\|(---\|)+$", md, flags=re.M))


def test_report_numbers_come_from_the_run(demo_dir):
    out, _ = demo_dir
    md = (out / "report.md").read_text()
    # Theorem 5's bound (129 + sqrt 17121)/30 and the sharp convexity bound (53 + 2 sqrt 646)/15
    assert f"{(129 + 17121 ** 0.5) / 30:.8g}" in md
    assert f"{(53 + 2 * 646 ** 0.5) / 15:.7g}" in md
    # cubic B-spline on the square of side 4: corner distance 2 sqrt(2)/3 (limit point (P_-1 + 4 P_0 + P_1)/6)
    row = [line for line in md.splitlines() if line.startswith("| square | bspline")][0]
    assert f"{2 * 2 ** 0.5 / 3:.4g}" in row


def test_rerun_quiet_replaces_files(demo_dir, cli):
    out, _ = demo_dir
    keep = out / "mine.txt"
    keep.write_text("user file")
    before = (out / "report.md").stat().st_mtime_ns
    r = cli("demo", "-o", out, "--quiet")
    assert r.returncode == 0 and r.stdout == "" and r.stderr == ""
    assert (out / "report.md").stat().st_mtime_ns >= before
    assert keep.read_text() == "user file"  # other files are left alone
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".subdiv-demo-")]


def test_output_is_a_file(tmp_path, cli):
    f = tmp_path / "taken"
    f.write_text("x")
    r = cli("demo", "-o", f)
    assert r.returncode == 1
    assert r.stderr.strip() == f"subdiv: error: cannot write the demo into {str(f)!r}: it exists and is not a directory"


def test_failure_leaves_nothing_partial(tmp_path, monkeypatch):
    def boom(doc, out):
        raise RuntimeError("step failed")

    real = dict(demo_mod.STEPS)["curvature"]
    monkeypatch.setattr(demo_mod, "STEPS", (("curvature", real), ("boom", boom)))
    target = tmp_path / "out"
    with pytest.raises(RuntimeError, match="step failed"):
        demo_mod.build_demo(str(target))
    assert not target.exists()
    assert os.listdir(tmp_path) == []  # the staging directory with the curvature figures is gone


def test_progress_bar_on_a_terminal(tmp_path, monkeypatch):
    real = dict(demo_mod.STEPS)["curvature"]
    monkeypatch.setattr(demo_mod, "STEPS", (("curvature", real),))
    stream = io.StringIO()
    with Progress(2, "subdiv demo", enabled=True, stream=stream) as bar:
        names = demo_mod.build_demo(str(tmp_path / "o"), progress=bar)
    text = stream.getvalue()
    assert "subdiv demo [" in text and "2/2" in text and "curvature" in text
    assert {"curvature.png", "curvature_combs.svg", "report.md", "report.html"} <= set(names)
    assert oct(os.stat(tmp_path / "o" / "report.html").st_mode & 0o044) != "0o0"  # readable by others


def test_document_rendering_escapes(tmp_path):
    d = Document("T <1>")
    d.heading("Sec")
    d.para("use `a|b` & <c>")
    d.table(["k", "v|w"], [["a|b", "<x>"]], caption="Cap")
    d.unavailable("part X", "module missing")
    md = d.to_markdown()
    assert "| k | v\\|w |" in md and "| a\\|b | <x> |" in md
    assert "> **Not available:** part X — module missing" in md
    html = d.to_html(str(tmp_path))
    assert "<code>a|b</code> &amp; &lt;c&gt;" in html and "<td>&lt;x&gt;</td>" in html
    assert "<caption>Cap</caption>" in html and 'class="na"' in html and "<h1>T &lt;1&gt;</h1>" in html
