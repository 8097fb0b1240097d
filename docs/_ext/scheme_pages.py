"""Generate the per-scheme pages, the API page and the notes index from the code.

Pages are written at ``builder-inited`` from the registry and the analysis, so the
site never drifts from what the library does.
"""

from __future__ import annotations

import importlib
import os
import pkgutil

HIDDEN_MODULES = ("subdiv.cli", "subdiv.catalog", "subdiv.web.static")


def _write(path: str, text: str) -> None:
    os.makedirs(os.path.dirname(path), exist_ok=True)
    old = open(path).read() if os.path.exists(path) else None
    if old != text:  # keep mtimes so incremental builds stay incremental
        with open(path, "w") as fh:
            fh.write(text)


def _title(text: str, ch: str = "=") -> str:
    return f"{text}\n{ch * len(text)}\n"


def _analysis_rows(s) -> list:
    try:
        from subdiv.analysis import analyze
    except ImportError:
        return []
    d = analyze(s).to_dict()
    rows = []
    for key, label in (("continuity", "proven smoothness C^k"), ("generation_degree", "generation degree"),
                       ("reproduction_degree", "reproduction degree"), ("support", "support of the basic limit function"),
                       ("symmetric", "symmetric"), ("interpolating", "interpolating")):
        if key in d:
            rows.append((label, d[key]))
    return rows


def scheme_page(desc: dict) -> str:
    import subdiv

    name = desc["name"]
    out = [_title(f"``{name}``"), "", desc["summary"] + ".", ""]
    if desc["reference"]:
        out += [f"Reference: {desc['reference']}.", ""]
    if desc["params"]:
        out += ["Parameters:", ""]
        out += [f"* ``{p['name']}`` ({p['kind']}, default ``{p['default']}``): {p['doc'] or '-'}" for p in desc["params"]]
        out.append("")
    if name == "custom":
        out += ["A user-supplied mask; see :func:`subdiv.catalog.custom.parse_mask_text` for the text forms.", ""]
        return "\n".join(out)
    s = subdiv.scheme(name)
    m = s.mask(0)
    exact = m.is_exact
    out += [_title("Mask" + ("" if s.stationary else " at level 0"), "-"), "",
            f"start index {m.start}; coefficients ``a_{m.start} .. a_{m.end}``:", "",
            "``" + " ".join(str(c) if exact else f"{float(c):.12g}" for c in m.coeffs) + "``", ""]
    for label, r in (("even", m.even_rule), ("odd", m.odd_rule)):
        out += [f"* {label} rule on ``p_(i{r.offset:+d}) ..``: ``" +
                " ".join(str(c) if exact else f"{float(c):.12g}" for c in r.coeffs) + "``"]
    out.append("")
    if exact:
        import sympy

        out += ["Symbol:", "", ".. math::", "", "   a(z) = " + sympy.latex(sympy.factor(m.symbol())), ""]
    rows = _analysis_rows(s) if s.stationary else []
    if rows:
        out += [_title("What subdiv proves", "-"), "", ".. list-table::", "   :widths: 40 60", ""]
        for label, value in rows:
            out += [f"   * - {label}", f"     - {value}"]
        out += ["", f"Run ``subdiv analyze {name} --json`` for the full proof.", ""]
    out += [_title("Basic limit function", "-"), "", ".. plot::", "",
            "   import numpy as np, matplotlib.pyplot as plt, subdiv",
            f"   s = subdiv.scheme({name!r})",
            "   n, lv = 24, 7",
            "   delta = np.zeros(n); delta[n // 2] = 1.0",
            "   y = s.refine(delta, lv)",
            "   c = (s.mask(0).start + s.mask(0).end) / 2  # output i of a step sits at (i - c)/2",
            "   t = np.arange(len(y)) / 2 ** lv - c * (1 - 2.0 ** -lv) - n // 2",
            "   fig, ax = plt.subplots(figsize=(6, 2.8))",
            "   ax.plot(t, y, label=s.name)",
            "   ax.set_xlim(-6, 6); ax.set_xlabel('t'); ax.set_ylabel('phi(t)'); ax.legend()",
            "   ax.set_title('basic limit function (level-7 refinement of a unit impulse)')",
            "   fig.tight_layout()", ""]
    return "\n".join(out)


def generate(app) -> None:
    import subdiv

    src = app.srcdir
    descs = subdiv.schemes()
    names = [d["name"] for d in descs]
    _write(os.path.join(src, "schemes", "index.rst"),
           _title("Schemes") + "\nEvery scheme of the registry (``subdiv schemes``), generated from the code.\n\n"
           ".. toctree::\n   :maxdepth: 1\n\n" + "".join(f"   {n}\n" for n in names))
    for d in descs:
        _write(os.path.join(src, "schemes", f"{d['name']}.rst"), scheme_page(d))
    # API: every public module of the package, automodule each
    mods = []
    for info in pkgutil.walk_packages(subdiv.__path__, "subdiv."):
        n = info.name
        if any(n == h or n.startswith(h + ".") for h in HIDDEN_MODULES) or any(p.startswith("_") for p in n.split(".")):
            continue
        try:
            importlib.import_module(n)
        except ImportError:
            continue
        mods.append(n)
    api = [_title("API reference"), "", "Every public module, generated from the docstrings.", ""]
    for n in sorted(mods):
        # packages document only what they define (their re-exports are documented where they live)
        is_pkg = hasattr(importlib.import_module(n), "__path__")
        api += [_title(f"``{n}``", "-"), "", f".. automodule:: {n}", "   :members:"]
        api += ["   :ignore-module-all:", ""] if is_pkg else [""]
    _write(os.path.join(src, "api.rst"), "\n".join(api))
    notes = sorted(f[:-3] for f in os.listdir(src) if f.endswith(".md"))
    _write(os.path.join(src, "notes.rst"),
           _title("Design notes and findings") + "\nShort records of the decisions behind the product: conventions, "
           "what the papers got wrong and what our exact analysis proves instead, measurements.\n\n"
           ".. toctree::\n   :maxdepth: 1\n\n" + "".join(f"   {n}\n" for n in notes))


def setup(app):
    app.connect("builder-inited", generate)
    return {"version": "1", "parallel_read_safe": True}
