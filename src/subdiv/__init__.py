"""subdiv: binary subdivision curves, designed, refined fast and analysed exactly.

>>> import subdiv
>>> s = subdiv.scheme("tan4")
>>> s.mask().coeffs[0]
Fraction(-15, 608)
"""

from .errors import (FormatError, LevelsError, MaskError, ParameterError, PointsError,
                     ResourceLimitError, SubdivError, UnknownSchemeError)
from .mask import Mask, Rule
from .registry import scheme, schemes, spec
from .scheme import Scheme

__version__ = "0.1.0"

__all__ = ["Mask", "Rule", "Scheme", "scheme", "schemes", "spec", "refine", "refine_many",
           "SubdivError", "UnknownSchemeError", "ParameterError", "MaskError", "PointsError",
           "LevelsError", "ResourceLimitError", "FormatError", "analyze"]


def refine(points, scheme_name, levels: int = 1, closed: bool = True, boundary=None, **params):
    """Refine ``points`` with the named scheme: ``subdiv.refine(pts, "tan4", 3)``."""
    return scheme(scheme_name, **params).refine(points, levels, closed=closed, boundary=boundary)


def refine_many(curves, scheme_name, levels: int = 1, closed: bool = True, boundary=None, **params):
    """Refine many curves with the named scheme; returns a list of arrays."""
    return scheme(scheme_name, **params).refine_many(curves, levels, closed=closed, boundary=boundary)


def __getattr__(name):
    # Heavy parts (SymPy analysis, plotting) load on first use, keeping `import subdiv` fast.
    if name == "analyze":
        from .analysis import analyze

        return analyze
    raise AttributeError(f"module 'subdiv' has no attribute {name!r}")
