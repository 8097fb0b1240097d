"""Figures of the papers and of the product, drawn with matplotlib (optional extra ``plot``).

Each module draws one group of figures from the public API only.  Use
:func:`save_figure` so every figure is written as PNG and SVG atomically.
"""

from .common import new_figure, save_figure

__all__ = ["new_figure", "save_figure"]
