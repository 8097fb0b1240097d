"""Validity of polygons before and after smoothing (shapely's OGC rules).

Smoothing never returns an invalid polygon silently: an invalid input is
refused with shapely's reason, and a result that became invalid (a ring that
now crosses itself or another ring) is reported instead of returned.
"""

from __future__ import annotations

from .errors import GeometryError

_AREAL = ("Polygon", "MultiPolygon")


def reason(geometry) -> str:
    """Shapely's explanation of why ``geometry`` is invalid (``"Valid Geometry"`` if it is)."""
    from shapely.validation import explain_validity

    return explain_validity(geometry)


def check_input(geometry, where: str = "") -> None:
    """Raise :class:`GeometryError` for an invalid input polygon."""
    if geometry.geom_type in _AREAL and not geometry.is_valid:
        raise GeometryError(f"{where}input {geometry.geom_type} is invalid ({reason(geometry)}); "
                            f"repair it first, e.g. with shapely.make_valid")


def check_output(geometry, where: str = "") -> None:
    """Raise :class:`GeometryError` if smoothing made a polygon invalid."""
    if geometry.geom_type in _AREAL and not geometry.is_valid:
        raise GeometryError(f"{where}smoothed {geometry.geom_type} is invalid ({reason(geometry)}); "
                            f"use fewer levels, an interpolating scheme such as dlg, or keep corners")
