"""The error of a geometry that cannot be smoothed into a valid one."""

from __future__ import annotations

from ..errors import SubdivError


class GeometryError(SubdivError, ValueError):
    """An empty-of-meaning, invalid or unsupported geometry, or an invalid smoothing result."""
