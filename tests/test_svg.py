"""SVG output: every refined point is in the path, control polygons only on request, y axis up."""

import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import subdiv
from subdiv.errors import FormatError
from subdiv.io import Document
from subdiv.io.svg import write_svg

NS = {"s": "http://www.w3.org/2000/svg"}


def path_points(d):
    return np.array([[float(x), float(y)] for x, y in re.findall(r"[ML](\S+) (\S+)", d)])


def test_paths_hold_the_refined_points_exactly():
    P = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], float)
    R = subdiv.refine(P, "tan4", 3)
    root = ET.fromstring(write_svg(Document([P], [True]), [R], {}))
    paths = root.findall(".//s:g[@class='curves']/s:path", NS)
    assert len(paths) == 1 and paths[0].get("d").endswith("Z")
    np.testing.assert_array_equal(path_points(paths[0].get("d")), R)  # repr() round-trips floats
    assert root.findall(".//s:g[@class='control']", NS) == []
    assert "scale(1,-1)" in root.find("s:g", NS).get("transform")


def test_control_polygon_on_request_and_viewbox_contains_everything():
    P = np.array([[0, 0], [4, 2], [8, -1], [12, 3]], float)
    R = subdiv.refine(P, "dlg", 2, closed=False)
    root = ET.fromstring(write_svg(Document([P], [False]), [R], {"control": True}))
    ctrl = root.findall(".//s:g[@class='control']/s:path", NS)
    assert len(ctrl) == 1 and not ctrl[0].get("d").endswith("Z")
    np.testing.assert_array_equal(path_points(ctrl[0].get("d")), P)
    assert len(root.findall(".//s:circle", NS)) == 4
    x, y, w, h = map(float, root.get("viewBox").split())
    # y is flipped: data y in [-1, 3] is drawn in [-3, 1]
    assert x < 0 and x + w > 12 and y < -3 and y + h > 1


def test_cli_svg_from_geojson(cli, tmp_path):
    p, out = tmp_path / "in.geojson", tmp_path / "out.svg"
    p.write_text(json.dumps({"type": "Polygon", "coordinates": [[[0, 0], [3, 0], [3, 3], [0, 3], [0, 0]],
                                                                [[1, 1], [1, 2], [2, 2], [2, 1], [1, 1]]]}))
    r = cli("refine", p, "-o", out, "--scheme", "chaikin", "--levels", "2", "--svg-control", "-q")
    assert r.returncode == 0, r.stderr
    root = ET.fromstring(out.read_text())
    assert len(root.findall(".//s:g[@class='curves']/s:path", NS)) == 2
    assert len(root.findall(".//s:g[@class='control']/s:path", NS)) == 2


def test_svg_errors(cli, tmp_path):
    with pytest.raises(FormatError, match="SVG needs 2-D points"):
        write_svg(Document([np.zeros((3, 1))], [False]), [np.zeros((5, 1))], {})
    with pytest.raises(FormatError, match="nothing to draw"):
        write_svg(Document([], []), [], {})
    p = tmp_path / "in.svg"
    p.write_text("<svg/>")
    r = cli("refine", p, "-o", tmp_path / "o.csv", "--scheme", "dlg", "--levels", "1")
    assert r.returncode == 1 and "cannot read file" in r.stderr and "unknown format" in r.stderr
