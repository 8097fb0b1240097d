"""Resolve cross-references to re-exported names (``subdiv.Mask``) to where they are documented.

The API page documents each object once, in the module that defines it
(``subdiv.mask.Mask``), yet docstrings naturally write the public spelling
``subdiv.Mask`` or a bare name of their own module (``LevelsError``).  With
``nitpicky`` on, Sphinx would flag those as broken; this handler imports the
target, finds the defining module and retries there.  A name that does not
import stays unresolved, so a truly broken reference still fails the build.
"""

from __future__ import annotations

import importlib
import inspect


def _lookup(path: str):
    """Import the longest module prefix of ``path`` and getattr the rest; (canonical path, found)."""
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        canonical = ".".join(parts[:cut])
        for i, name in enumerate(parts[cut:], start=cut):
            try:
                obj = getattr(obj, name)
            except AttributeError:
                return None
            if inspect.ismodule(obj):
                canonical = obj.__name__
            elif i == cut and (inspect.isclass(obj) or inspect.isfunction(obj)):
                # the first attribute fixes the defining place; deeper names (methods) follow it
                canonical = f"{obj.__module__}.{obj.__qualname__}"
            else:
                canonical = f"{canonical}.{name}"
        return canonical
    return None


def resolve(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip("~.")
    mod, cls = node.get("py:module"), node.get("py:class")
    candidates = [target]
    if mod and cls:
        candidates.append(f"{mod}.{cls}.{target}")
    if mod:
        candidates.append(f"{mod}.{target}")
    domain = env.get_domain("py")
    for cand in candidates:
        canonical = _lookup(cand)
        if canonical is None or canonical == node["reftarget"]:
            continue
        new = node.deepcopy()
        new["reftarget"] = canonical
        ref = domain.resolve_xref(env, node.get("refdoc", ""), app.builder, node["reftype"], canonical, new,
                                  contnode)
        if ref is not None:
            return ref
    return None


def setup(app):
    app.connect("missing-reference", resolve)
    return {"version": "1", "parallel_read_safe": True}
