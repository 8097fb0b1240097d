"""A small run of benchmarks/load_server.py: concurrent valid and invalid requests on loopback.

The full run (20 000 requests) is ``python benchmarks/load_server.py``; this
one sends a few hundred so that CI notices a 5xx, a dead server or a leak.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

pytest.importorskip("subdiv.web.server")

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "load_server.py"


def load_module():
    spec = importlib.util.spec_from_file_location("load_server", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_small_load_run(tmp_path):
    mod = load_module()
    out = tmp_path / "load.json"
    report = mod.run(requests=340, concurrency=4, duration=120, warmup=34, output=out)
    assert report["five_xx"] == 0 and report["transport_errors"] == 0, report["status_by_kind"]
    assert report["unexpected_status"] == {} and report["server_alive_at_end"]
    assert report["server_tracebacks"] == 0
    assert report["requests_sent"] == 340
    # every kind of the mix was sent (340 = 20 rounds of the 17 kinds) and got its expected class
    assert set(report["status_by_kind"]) == {k for k, *_ in mod.MIX}
    assert all(sum(v.values()) == 20 for v in report["status_by_kind"].values())
    lat = report["latency_overall"]
    assert 0 < lat["p50_ms"] <= lat["p90_ms"] <= lat["p99_ms"] <= lat["max_ms"]
    assert report["rss_growth_mib"] is None or report["rss_growth_mib"] <= report["rss_slack_mib"]
    assert json.loads(out.read_text())["passed"] is True


def test_percentiles_nearest_rank():
    mod = load_module()
    p = mod.percentiles([i / 1000 for i in range(1, 101)])  # 1..100 ms
    assert (p["p50_ms"], p["p90_ms"], p["p99_ms"], p["max_ms"]) == pytest.approx((50, 90, 99, 100))
