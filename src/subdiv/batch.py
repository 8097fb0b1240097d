"""Distributed batches: smooth a large feature collection with Dask, streaming in and out.

Input and output are read and written one chunk of features at a time; at
most ``max_in_flight`` chunks are on the cluster at once and results are
written in input order as soon as the oldest chunk is done, so memory stays
bounded by ``chunk_size * max_in_flight`` features whatever the file size.
Every feature goes through :func:`subdiv.gis.smooth`, so a batch gives the
same coordinates as the direct call.  A feature that fails is reported with
its index (0-based, in file order) and left out (or copied unchanged with
``keep_failed``); the others complete.

Formats (by extension, the same for input and output):

* GeoJSON-lines ``.geojsonl`` / ``.geojsons`` / ``.ndjson`` / ``.jsonl``: one Feature per line.
* CSV ``.csv``: a ``wkt`` or ``geometry`` column of WKT; the other columns are kept as text.
* GeoParquet ``.parquet``: the primary geometry column (WKB) from the ``geo`` metadata;
  the other columns are kept.

Needs the ``dask`` and ``gis`` extras.
"""

from __future__ import annotations

import csv
import json
import os
import sys
from collections import deque
from dataclasses import dataclass, field

from .errors import FormatError, ParameterError, SubdivError

__all__ = ["smooth_batch", "BatchReport", "BATCH_FORMATS"]

BATCH_FORMATS = {".geojsonl": "geojsonl", ".geojsons": "geojsonl", ".ndjson": "geojsonl", ".jsonl": "geojsonl",
                 ".csv": "csv", ".parquet": "parquet", ".geoparquet": "parquet"}
_WKT_COLUMNS = ("wkt", "geometry", "WKT", "geom")


@dataclass
class BatchReport:
    """Outcome of a batch: how many features, and ``(index, message)`` of each failure."""

    total: int = 0
    failed: list = field(default_factory=list)

    @property
    def ok(self) -> int:
        return self.total - len(self.failed)


def _format_of(path: str) -> str:
    ext = os.path.splitext(path)[1].lower()
    if ext not in BATCH_FORMATS:
        known = ", ".join(sorted(k.lstrip(".") for k in BATCH_FORMATS))
        raise FormatError(f"cannot batch {path!r}: unknown format (known: {known})")
    return BATCH_FORMATS[ext]


# -- work done on the cluster ---------------------------------------------------
def _smooth_one(fmt, item, scheme, params, options):
    import shapely

    from .gis import smooth
    from .gis.wkt import to_wkt
    from .io.geojson import map_feature, parse_json

    if fmt == "geojsonl":
        feature = parse_json(item, "input")
        map_feature(feature, lambda pts, closed, where: pts, "feature")  # validates, raises FormatError
        if feature["geometry"] is None:
            return json.dumps(feature)
        out = smooth(shapely.geometry.shape(feature["geometry"]), scheme, **options, **params)
        feature = {k: v for k, v in feature.items() if k != "bbox"}
        feature["geometry"] = shapely.geometry.mapping(out)
        return json.dumps(feature)
    if fmt == "csv":
        col, row = item
        try:
            g = shapely.from_wkt(row[col])
        except shapely.errors.GEOSException as exc:
            raise FormatError(f"malformed WKT: {exc}") from None
        row = dict(row)
        row[col] = to_wkt(smooth(g, scheme, **options, **params))
        return row
    if item is None:
        return None
    try:
        g = shapely.from_wkb(item)
    except shapely.errors.GEOSException as exc:
        raise FormatError(f"malformed WKB: {exc}") from None
    return shapely.to_wkb(smooth(g, scheme, **options, **params))


def smooth_chunk(fmt, start, items, scheme, params, options, keep_failed=False):
    """Smooth the features ``items`` (numbered from ``start``); returns ``(results, failures)``.

    Runs on a worker.  A failed feature's result is None (or the input with
    ``keep_failed``); its failure is ``(index, message)``.
    """
    results, failures = [], []
    for k, item in enumerate(items):
        try:
            results.append(_smooth_one(fmt, item, scheme, params, options))
        except SubdivError as exc:
            failures.append((start + k, str(exc)))
            results.append(item if keep_failed else None)
        except Exception as exc:  # a bug or a library error must not sink the other features
            failures.append((start + k, f"internal error: {type(exc).__name__}: {exc}"))
            results.append(item if keep_failed else None)
    return results, failures


# -- streaming readers and writers (driver side) ----------------------------------
def _chunks(iterable, size):
    buf = []
    for x in iterable:
        buf.append(x)
        if len(buf) == size:
            yield buf
            buf = []
    if buf:
        yield buf


class _GeoJSONLines:
    def __init__(self, src, dst):
        self.fin = open(src, encoding="utf-8-sig")
        self.fout = open(dst, "w", encoding="utf-8")

    def count(self, src):
        with open(src, encoding="utf-8-sig") as fh:
            return sum(1 for line in fh if line.strip().lstrip("\x1e"))

    def chunks(self, size):
        lines = (line.strip().lstrip("\x1e") for line in self.fin)
        return _chunks((line for line in lines if line), size)

    def write(self, results, failed, keep_failed):
        for k, r in enumerate(results):
            if keep_failed or k not in failed:
                self.fout.write(r + "\n")

    def close(self):
        self.fin.close()
        self.fout.close()


class _CSV:
    def __init__(self, src, dst):
        csv.field_size_limit(min(sys.maxsize, 2 ** 31 - 1))  # one WKT cell can be large
        self.fin = open(src, newline="", encoding="utf-8-sig")
        self.fout = open(dst, "w", newline="", encoding="utf-8")
        self.reader = csv.DictReader(self.fin)
        names = self.reader.fieldnames or []
        col = next((c for c in _WKT_COLUMNS if c in names), None)
        if col is None:
            self.close()
            raise FormatError(f"{src}: CSV needs a geometry column named one of {', '.join(_WKT_COLUMNS)} "
                              f"(columns: {', '.join(names) or 'none'})")
        self.col = col
        self.writer = csv.DictWriter(self.fout, fieldnames=names, lineterminator="\n")
        self.writer.writeheader()

    def count(self, src):
        with open(src, newline="", encoding="utf-8-sig") as fh:
            return max(sum(1 for _ in csv.reader(fh)) - 1, 0)

    def chunks(self, size):
        return _chunks(((self.col, row) for row in self.reader), size)

    def write(self, results, failed, keep_failed):
        for k, r in enumerate(results):
            if keep_failed or k not in failed:
                self.writer.writerow(r[1] if isinstance(r, tuple) else r)

    def close(self):
        self.fin.close()
        self.fout.close()


class _Parquet:
    """GeoParquet: the geometry column travels to the workers, the other columns wait here."""

    def __init__(self, src, dst_path):
        import pyarrow.parquet as pq

        try:
            self.file = pq.ParquetFile(src)
        except Exception as exc:
            raise FormatError(f"{src}: not a Parquet file ({exc})") from None
        meta = self.file.schema_arrow.metadata or {}
        geo = json.loads(meta.get(b"geo", b"{}") or b"{}")
        self.col = geo.get("primary_column", "geometry")
        if self.col not in self.file.schema_arrow.names:
            raise FormatError(f"{src}: no geometry column {self.col!r} (GeoParquet 'geo' metadata or a "
                              f"'geometry' column of WKB)")
        self.schema = self.file.schema_arrow
        self.dst_path = dst_path
        self.writer = None
        self.pending = deque()

    def count(self, src):
        return self.file.metadata.num_rows

    def chunks(self, size):
        # one chunk per record batch, so that results line up with the batches waiting here
        for batch in self.file.iter_batches(batch_size=size):
            self.pending.append(batch)
            yield batch.column(self.col).to_pylist()

    def write(self, results, failed, keep_failed):
        import pyarrow as pa
        import pyarrow.parquet as pq

        batch = self.pending.popleft()
        geoms = pa.array(results, type=pa.binary())
        cols = [geoms if n == self.col else batch.column(n) for n in batch.schema.names]
        table = pa.Table.from_batches([pa.RecordBatch.from_arrays(cols, schema=self.schema)])
        if not keep_failed and failed:
            table = table.filter(pa.array([k not in failed for k in range(len(results))]))
        if self.writer is None:
            self.writer = pq.ParquetWriter(self.dst_path, self.schema)
        self.writer.write_table(table)

    def close(self):
        if self.writer is None:
            import pyarrow.parquet as pq

            self.writer = pq.ParquetWriter(self.dst_path, self.schema)
        self.writer.close()


def _client(scheduler, client, timeout):
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise ParameterError("batches need Dask: pip install 'subdiv[dask]'") from exc
    if client is not None:
        return client, None, None
    if scheduler:
        try:
            return Client(scheduler, timeout=timeout), None, None
        except (OSError, TimeoutError) as exc:
            raise ParameterError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from None
    cluster = LocalCluster(n_workers=min(2, os.cpu_count() or 1), threads_per_worker=1,
                           dashboard_address=None, silence_logs=40)
    return Client(cluster, timeout=timeout), cluster, True


def smooth_batch(src: str, dst: str, scheme="tan4", levels: int = 4, *, scheduler: str | None = None,
                 client=None, chunk_size: int = 256, max_in_flight: int = 8, keep_failed: bool = False,
                 progress=None, timeout: float = 600, **options) -> BatchReport:
    """Smooth every feature of ``src`` into ``dst`` on a Dask cluster.

    Parameters
    ----------
    src, dst : str
        Paths of the same batch format (see the module docstring).
    scheme : str or Scheme
        Scheme name (its parameters go in ``params=dict(...)``) or a Scheme.
    levels : int
        Subdivision levels (or ``max_segment=`` in ``options``).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default: a
        local cluster of up to 2 worker processes, closed afterwards.
    client : distributed.Client, optional
        Use this client instead.
    chunk_size, max_in_flight : int
        Features per task, tasks on the cluster at once (memory bound).
    keep_failed : bool
        Copy failed features unchanged instead of leaving them out.
    progress : subdiv.progress.Progress-like, optional
        Gets ``advance(n)`` per finished chunk.
    timeout : float
        Seconds to wait for one chunk before giving up (a stuck cluster
        must not hang the run).
    **options
        ``fixed_ends``, ``corners``, ``preserve_area``, ``max_segment``, ``vertices`` and
        ``params`` (scheme parameters), as for :func:`subdiv.gis.smooth`.

    Returns
    -------
    BatchReport

    Notes
    -----
    The output is written to a temporary file renamed over ``dst`` at the
    end: a run that stops with an error leaves no partial file.  Failed
    features do not stop the run; they are in the report.

    Examples
    --------
    >>> import json, os, tempfile
    >>> from distributed import Client
    >>> d = tempfile.mkdtemp()
    >>> src, dst = os.path.join(d, "in.geojsonl"), os.path.join(d, "out.geojsonl")
    >>> with open(src, "w") as f:
    ...     _ = f.write(json.dumps({"type": "Feature", "properties": {"id": 1},
    ...                 "geometry": {"type": "LineString", "coordinates": [[0, 0], [2, 0]]}}) + "\\n")
    >>> with Client(processes=False, n_workers=1, dashboard_address=None) as c:
    ...     report = smooth_batch(src, dst, "dlg", 2, client=c)
    >>> report.total, report.failed
    (1, [])
    >>> json.loads(open(dst).read())["geometry"]["coordinates"]
    [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.5, 0.0], [2.0, 0.0]]
    """
    from .engine.validate import as_levels
    from .gis.curves import resolve_scheme
    from .io.atomic import discard, publish, temporary_beside

    fmt = _format_of(src)
    if _format_of(dst) != fmt:
        raise FormatError(f"batch output must have the input's format ({fmt}); got {dst!r}")
    if not os.path.exists(src):
        raise FormatError(f"cannot read {src!r}: no such file")
    for name, v in (("chunk_size", chunk_size), ("max_in_flight", max_in_flight)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ParameterError(f"{name} must be a positive integer, got {v!r}")
    params = dict(options.pop("params", None) or {})
    unknown = sorted(set(options) - {"fixed_ends", "corners", "preserve_area", "max_segment", "vertices"})
    if unknown:
        raise ParameterError(f"unknown batch option {unknown[0]!r} (options: fixed_ends, corners, "
                             f"preserve_area, max_segment, vertices, params)")
    resolve_scheme(scheme, params)  # a bad scheme or level count fails here, before any cluster starts
    options["levels"] = as_levels(levels)
    scheme_name = scheme  # a name, or a Scheme (cloudpickle ships its mask function to the workers)
    fd, tmp = temporary_beside(dst, suffix=os.path.splitext(dst)[1])
    os.close(fd)  # each format's writer opens the file in its own way (text, or pyarrow's)
    report = BatchReport()
    c, cluster, _ = None, None, None
    try:
        io_ = {"geojsonl": _GeoJSONLines, "csv": _CSV, "parquet": _Parquet}[fmt](src, tmp)
        try:
            if progress is not None and getattr(progress, "enabled", True):
                progress.total = max(io_.count(src), 1)
            c, cluster, _ = _client(scheduler, client, timeout)
            _run(c, io_, fmt, scheme_name, params, options, chunk_size, max_in_flight, keep_failed,
                 progress, timeout, report)
        finally:
            io_.close()
    except BaseException:
        discard(tmp)
        raise
    else:
        publish(tmp, dst)
    finally:
        if cluster is not None:
            c.close()
            cluster.close()
    report.failed.sort()
    return report


def _run(c, io_, fmt, scheme, params, options, chunk_size, max_in_flight, keep_failed, progress, timeout,
         report):
    from distributed import TimeoutError as DaskTimeout

    in_flight = deque()

    def drain_one():
        fut, first, n = in_flight.popleft()
        try:
            results, failures = fut.result(timeout=timeout)
        except (DaskTimeout, TimeoutError):
            raise SubdivError(f"a chunk took longer than {timeout:g} s; is the cluster alive?") from None
        io_.write(results, {i - first for i, _ in failures}, keep_failed)
        report.failed.extend(failures)
        report.total += n
        if progress is not None:
            progress.advance(n)

    start = 0
    for chunk in io_.chunks(chunk_size):
        in_flight.append((c.submit(smooth_chunk, fmt, start, chunk, scheme, params, options, keep_failed,
                                   pure=False), start, len(chunk)))
        start += len(chunk)
        if len(in_flight) >= max_in_flight:
            drain_one()
    while in_flight:
        drain_one()
