"""Shared figure plumbing: headless backend, consistent style, atomic PNG+SVG output."""

from __future__ import annotations

import io
import os


def _pyplot():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def new_figure(ncols: int = 1, nrows: int = 1, size=(5.0, 4.0), **kw):
    """A figure with ``nrows x ncols`` axes, each ``size`` inches."""
    plt = _pyplot()
    fig, axes = plt.subplots(nrows, ncols, figsize=(size[0] * ncols, size[1] * nrows), squeeze=False, **kw)
    return fig, axes


def save_figure(fig, stem: str, formats=("png", "svg"), dpi: int = 150) -> list:
    """Write ``fig`` to ``stem.png`` and ``stem.svg`` (atomically); returns the paths; closes ``fig``."""
    from ..io.atomic import write_text_atomic

    plt = _pyplot()
    paths = []
    try:
        os.makedirs(os.path.dirname(os.path.abspath(stem)), exist_ok=True)
        for fmt in formats:
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight", metadata=_metadata(fmt))
            path = f"{stem}.{fmt}"
            write_text_atomic(path, buf.getvalue())
            paths.append(path)
    finally:
        plt.close(fig)
    return paths


def _metadata(fmt: str) -> dict:
    # Fixed metadata keeps the files reproducible from run to run.
    if fmt == "svg":
        return {"Date": None}
    if fmt == "png":
        return {"Software": None}
    return {}
