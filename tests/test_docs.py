"""The documentation site builds from a clean tree with warnings as errors, gallery examples included."""

import os
import runpy
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _sphinx(src, out, env=None):
    return subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(src),
                           str(out)], capture_output=True, text=True, env=env, timeout=900)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """One full build of a fresh copy of docs/ and examples/ (generated files left out, as in a clone)."""
    pytest.importorskip("sphinx")
    pytest.importorskip("sphinx_gallery")
    pytest.importorskip("numpydoc")
    pytest.importorskip("myst_parser")
    tmp = tmp_path_factory.mktemp("site")
    src = tmp / "docs"
    shutil.copytree(ROOT / "docs", src, ignore=shutil.ignore_patterns("_build", "auto_examples", "schemes",
                                                                       "api.rst", "notes.rst", "gen_modules",
                                                                       "sg_execution_times.rst"))
    shutil.copytree(ROOT / "examples", tmp / "examples")
    r = _sphinx(src, tmp / "html", dict(os.environ, MPLBACKEND="Agg"))
    return r, tmp / "html"


def test_sphinx_build_without_warnings(site):
    r, html = site
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-4000:]
    assert (html / "index.html").exists()
    assert (html / "schemes" / "tan4.html").exists()
    assert "basic limit function" in (html / "schemes" / "tan4.html").read_text()


def test_every_gallery_example_is_executed_and_has_a_figure(site):
    r, html = site
    assert r.returncode == 0, r.stderr[-4000:]
    scripts = sorted(p.stem for p in (ROOT / "examples").glob("plot_*.py"))
    assert len(scripts) >= 5  # the five tutorials of issue 11
    pages = sorted(p.stem for p in (html / "auto_examples").glob("plot_*.html"))
    assert pages == scripts
    images = {p.name for p in (html / "_images").glob("sphx_glr_plot_*.png")}
    for name in scripts:
        assert f"sphx_glr_{name}_001.png" in images, name


def test_every_scheme_and_note_has_a_page(site):
    import subdiv

    r, html = site
    assert r.returncode == 0, r.stderr[-4000:]
    for d in subdiv.schemes():
        assert (html / "schemes" / f"{d['name']}.html").exists(), d["name"]
    for note in (ROOT / "docs").glob("*.md"):
        assert (html / f"{note.stem}.html").exists(), note.name
    nonstat = (html / "schemes" / "siddiqi-younis.html").read_text()
    assert "Masks per level" in nonstat and "asymptotic equivalence" in nonstat
    tan = (html / "schemes" / "tan.html").read_text()
    assert "Mask in terms of the parameters" in tan
    assert str(_tan4_c3_norm()) in tan


def _tan4_c3_norm():
    """||S_4 / 2||_inf of scheme (5), by hand from its symbol -(1+z)^5 (15 z^2 - 68 z + 15) / (608 z^4).

    a^(4)(z) = (2z/(1+z))^4 a(z) = -(1+z)(15 z^2 - 68 z + 15)/38; halve it and take the larger
    sum of |coefficients| over the two parities.
    """
    from fractions import Fraction

    prod = [0] * 4  # (1 + z)(15 - 68 z + 15 z^2), ascending powers
    for i, p in enumerate((1, 1)):
        for j, q in enumerate((15, -68, 15)):
            prod[i + j] += p * q
    b = [Fraction(-c, 38) / 2 for c in prod]
    norm = max(sum(abs(c) for c in b[k::2]) for k in (0, 1))
    return norm


def test_conf_checks_every_cross_reference():
    ns = runpy.run_path(str(ROOT / "docs" / "conf.py"))
    assert ns["nitpicky"] is True
    assert "reexports" in ns["extensions"]


MINI_CONF = """
import sys
sys.path.insert(0, {ext!r})
extensions = ["sphinx.ext.autodoc", "reexports"]
nitpicky = True
"""


@pytest.mark.parametrize("target, ok", [("subdiv.Mask", True), ("subdiv.Mask.from_rules", True),
                                        ("subdiv.Mask.no_such_method", False), ("subdiv.no_such", False)])
def test_broken_cross_reference_fails_the_build(tmp_path, target, ok):
    """Re-exported names resolve to where they are documented; names that do not exist fail -W."""
    pytest.importorskip("sphinx")
    (tmp_path / "conf.py").write_text(MINI_CONF.format(ext=str(ROOT / "docs" / "_ext")))
    role = "meth" if target.count(".") == 2 else "class"
    (tmp_path / "index.rst").write_text(f"Test\n====\n\nSee :{role}:`{target}`.\n\n"
                                        ".. autoclass:: subdiv.mask.Mask\n   :members: from_rules\n")
    r = _sphinx(tmp_path, tmp_path / "html")
    if ok:
        assert r.returncode == 0, r.stderr
        assert 'href="#subdiv.mask.Mask' in (tmp_path / "html" / "index.html").read_text()
    else:
        assert r.returncode != 0
        assert f"reference target not found: {target}" in r.stderr
