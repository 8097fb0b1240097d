"""Exact analysis of subdivision masks (smoothness, reproduction, regions, limits).

Everything here works on :class:`~subdiv.mask.Mask` data with Fractions (or
SymPy for parametric families); floats appear only in the Hoelder bounds and
the non-stationary estimates, and are labelled there.
"""

from .report import Report, analyze

__all__ = ["analyze", "Report"]
