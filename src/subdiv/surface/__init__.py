"""Tensor-product subdivision surfaces: grids refined by two curve schemes, meshes, writers.

``refine`` lives in :mod:`.refine`; designs of exact surfaces of revolution
in :mod:`.revolution`; meshes with normals in :mod:`.mesh`; OBJ, STL and
glTF writers in :mod:`.export`.
"""

from .grid import as_grid
from .refine import output_shape, refine

__all__ = ["refine", "output_shape", "as_grid"]
