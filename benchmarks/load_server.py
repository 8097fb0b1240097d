"""Bounded load test of the playground server on 127.0.0.1.

Starts ``subdiv.web.server.serve`` in a child process on a free loopback port,
sends a fixed mix of valid and invalid requests from several client threads
until ``--requests`` are done or ``--duration`` seconds have passed, and
writes what it saw to ``benchmarks/results/load.json``:

* status counts per request kind, and the number of 5xx and transport errors
  (both must be zero);
* latency percentiles (p50, p90, p99, max) overall and per kind;
* the server's resident memory (``/proc/<pid>/status`` VmRSS) after a warm-up
  and at the end, sampled over the run; "not growing" means the end value
  stays within ``--rss-slack-mib`` of the post-warm-up value.

Exit status 0 when all three checks pass, 1 otherwise.  Only loopback is
ever contacted.  Run: ``python benchmarks/load_server.py [--requests N]``.
"""

from __future__ import annotations

import argparse
import http.client
import json
import math
import os
import subprocess
import sys
import threading
import time
from collections import Counter, defaultdict
from pathlib import Path

HOST = "127.0.0.1"
ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUTPUT = ROOT / "benchmarks" / "results" / "load.json"

_SQUARE = [[0, 0], [4, 0], [4, 4], [0, 4]]
_WAVE = [[i, (i * 7919) % 13 - 6] for i in range(60)]

# (kind, method, path, body or None, expected status class); bodies are bytes.
MIX = [
    ("refine-chaikin", "POST", "/api/refine", {"scheme": "chaikin", "points": _SQUARE, "levels": 5}, 2),
    ("refine-dlg-open", "POST", "/api/refine",
     {"scheme": "dlg", "params": {"w": "1/16"}, "points": _WAVE, "levels": 4, "closed": False}, 2),
    ("refine-tan-curvature", "POST", "/api/refine",
     {"scheme": "tan", "params": {"u": "1/2", "v": "1/2"}, "points": _WAVE, "levels": 3, "curvature": True}, 2),
    ("refine-trig", "POST", "/api/refine",
     {"scheme": "siddiqi-younis", "params": {"alpha": "pi/3"}, "points": _WAVE[:6], "levels": 6}, 2),
    ("analyze-dlg", "POST", "/api/analyze", {"scheme": "dlg", "params": {"w": "1/16"}}, 2),
    ("schemes", "GET", "/api/schemes", None, 2),
    ("page", "GET", "/", None, 2),
    ("bad-json", "POST", "/api/refine", b'{"scheme": "dlg", "points": [[0, 0]', 4),
    ("bad-field", "POST", "/api/refine", {"scheme": "dlg", "points": _SQUARE, "levels": 2, "colour": 1}, 4),
    ("bad-scheme", "POST", "/api/refine", {"scheme": "nope", "points": _SQUARE, "levels": 2}, 4),
    ("bad-param", "POST", "/api/refine",
     {"scheme": "dlg", "params": {"w": "1e999999999"}, "points": _SQUARE, "levels": 2}, 4),
    ("too-many-levels", "POST", "/api/refine", {"scheme": "dlg", "points": _SQUARE, "levels": 40}, 4),
    ("too-few-points", "POST", "/api/refine", {"scheme": "bspline", "params": {"degree": 9},
                                               "points": _SQUARE, "levels": 2}, 4),
    ("nan-literal", "POST", "/api/refine", b'{"scheme": "dlg", "points": [[NaN, 0]], "levels": 1}', 4),
    ("oversized-body", "POST", "/api/refine", b"[" + b"0," * (600 * 1024) + b"0]", 4),
    ("not-found", "GET", "/api/nothing", None, 4),
    ("wrong-method", "PUT", "/api/refine", b"{}", 4),
]


def _encode(body):
    if body is None or isinstance(body, bytes):
        return body
    return json.dumps(body).encode()


def rss_kib(pid: int) -> int | None:
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def start_server() -> tuple:
    """The child process and its port (read from the URL it prints once bound)."""
    code = ("import sys; from subdiv.web.server import serve; "
            "serve('127.0.0.1', 0, ready=lambda url: (print(url, flush=True)))")
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    line = proc.stdout.readline().strip()
    if not line.startswith(f"http://{HOST}:"):
        proc.kill()
        raise RuntimeError(f"server did not start: {line!r} {proc.stderr.read()[:500]}")
    return proc, int(line.rsplit(":", 1)[1].strip("/"))


def one_request(port: int, item, timeout: float) -> tuple:
    kind, method, path, body, _ = item
    data = _encode(body)
    headers = {"Content-Type": "application/json"} if data is not None else {}
    t0 = time.perf_counter()
    conn = http.client.HTTPConnection(HOST, port, timeout=timeout)
    try:
        conn.request(method, path, body=data, headers=headers)
        r = conn.getresponse()
        r.read()
        status = r.status
    except (OSError, http.client.HTTPException) as exc:
        status = f"transport: {type(exc).__name__}"
    finally:
        conn.close()
    return kind, status, time.perf_counter() - t0


def percentiles(values) -> dict:
    if not values:
        return {}
    v = sorted(values)

    def q(p):  # nearest rank: the smallest value with at least p% of the sample at or below it
        return v[min(len(v) - 1, max(0, math.ceil(p / 100 * len(v)) - 1))]

    return {"n": len(v), "p50_ms": 1e3 * q(50), "p90_ms": 1e3 * q(90), "p99_ms": 1e3 * q(99),
            "max_ms": 1e3 * v[-1]}


def run(requests: int = 2000, concurrency: int = 8, duration: float = 120.0, warmup: int = 200,
        rss_slack_mib: float = 25.0, timeout: float = 60.0, output: Path | None = DEFAULT_OUTPUT) -> dict:
    """Run the load test; returns (and writes) the report dictionary."""
    proc, port = start_server()
    try:
        for k in range(warmup):  # fill caches (analysis, fused tables) before the memory baseline
            one_request(port, MIX[k % len(MIX)], timeout)
        rss_start = rss_kib(proc.pid)
        lock = threading.Lock()
        results, samples = [], []
        next_index = [0]
        deadline = time.monotonic() + duration
        t_start = time.perf_counter()

        def worker():
            while True:
                with lock:
                    i = next_index[0]
                    if i >= requests or time.monotonic() > deadline:
                        return
                    next_index[0] += 1
                res = one_request(port, MIX[i % len(MIX)], timeout)
                with lock:
                    results.append(res)
                    if len(results) % 100 == 0:
                        samples.append((round(time.perf_counter() - t_start, 3), rss_kib(proc.pid)))

        threads = [threading.Thread(target=worker, daemon=True) for _ in range(concurrency)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        elapsed = time.perf_counter() - t_start
        rss_end = rss_kib(proc.pid)
        alive = proc.poll() is None
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        server_log = proc.stderr.read() if proc.stderr else ""

    expected = {kind: cls for kind, _, _, _, cls in MIX}
    status_counts = defaultdict(Counter)
    latency = defaultdict(list)
    unexpected = Counter()
    for kind, status, dt in results:
        status_counts[kind][str(status)] += 1
        latency[kind].append(dt)
        if not isinstance(status, int) or status // 100 != expected[kind]:
            unexpected[f"{kind}: {status}"] += 1
    five_xx = sum(c for k in status_counts.values() for s, c in k.items() if s.startswith("5"))
    transport = sum(c for k in status_counts.values() for s, c in k.items() if s.startswith("transport"))
    growth = None if rss_start is None or rss_end is None else (rss_end - rss_start) / 1024
    report = {
        "host": HOST, "requests_sent": len(results), "requests_planned": requests, "concurrency": concurrency,
        "duration_limit_s": duration, "elapsed_s": elapsed, "throughput_rps": len(results) / elapsed if elapsed else 0,
        "warmup_requests": warmup,
        "five_xx": five_xx, "transport_errors": transport, "unexpected_status": dict(unexpected),
        "server_alive_at_end": alive,
        "status_by_kind": {k: dict(v) for k, v in sorted(status_counts.items())},
        "latency_overall": percentiles([dt for _, _, dt in results]),
        "latency_by_kind": {k: percentiles(v) for k, v in sorted(latency.items())},
        "rss_kib_after_warmup": rss_start, "rss_kib_end": rss_end, "rss_growth_mib": growth,
        "rss_slack_mib": rss_slack_mib, "rss_samples": samples,
        "server_tracebacks": server_log.count("Traceback"),
    }
    report["passed"] = bool(five_xx == 0 and transport == 0 and alive and not unexpected
                            and (growth is None or growth <= rss_slack_mib))
    if output is not None:
        output = Path(output)
        output.parent.mkdir(parents=True, exist_ok=True)
        tmp = output.with_suffix(".tmp")
        tmp.write_text(json.dumps(report, indent=1) + "\n")
        os.replace(tmp, output)
    return report


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--requests", type=int, default=2000, help="requests after warm-up (default 2000)")
    p.add_argument("--concurrency", type=int, default=8, help="client threads (default 8)")
    p.add_argument("--duration", type=float, default=120.0, help="stop after this many seconds (default 120)")
    p.add_argument("--warmup", type=int, default=200, help="requests before the memory baseline (default 200)")
    p.add_argument("--rss-slack-mib", type=float, default=25.0, help="allowed RSS growth (default 25 MiB)")
    p.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="report path (default %(default)s)")
    a = p.parse_args(argv)
    if not (0 < a.requests <= 1_000_000 and 0 < a.concurrency <= 64 and 0 < a.duration <= 3600):
        p.error("requests, concurrency and duration must be positive and bounded "
                "(<= 1e6 requests, 64 threads, 3600 s)")
    r = run(a.requests, a.concurrency, a.duration, a.warmup, a.rss_slack_mib, output=a.output)
    lat = r["latency_overall"]
    print(f"{r['requests_sent']} requests in {r['elapsed_s']:.1f} s ({r['throughput_rps']:.0f}/s), "
          f"5xx {r['five_xx']}, transport errors {r['transport_errors']}, unexpected {sum(r['unexpected_status'].values())}, "
          f"p50 {lat.get('p50_ms', 0):.1f} ms, p99 {lat.get('p99_ms', 0):.1f} ms, "
          f"RSS growth {r['rss_growth_mib'] if r['rss_growth_mib'] is None else round(r['rss_growth_mib'], 1)} MiB "
          f"-> {'PASS' if r['passed'] else 'FAIL'}; report {a.output}")
    return 0 if r["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
