"""Scheme definitions; importing this package registers every module in it.

One module per scheme family.  Each module only declares data (masks as
exact rationals) and calls :func:`subdiv.registry.register`.
"""

import importlib
import pkgutil

for _info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
    importlib.import_module(f"{__name__}.{_info.name}")
