"""Sphinx configuration of the subdiv documentation site.

Build: ``python -m sphinx -W -b html docs docs/_build/html`` (warnings are errors);
preview: ``python -m http.server -d docs/_build/html 8000``.
"""

import os
import sys

sys.path.insert(0, os.path.abspath("_ext"))

project = "subdiv"
author = "the subdiv developers"
copyright = "2026, the subdiv developers"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.intersphinx",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
    "matplotlib.sphinxext.plot_directive",
    "scheme_pages",
    "reexports",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip",
                    "**/*.codeobj.json"]
templates_path = []
html_theme = "alabaster"
html_static_path = []
html_theme_options = {"description": "binary subdivision curves", "page_width": "1100px"}

autosummary_generate = True
autodoc_default_options = {"members": True, "undoc-members": True, "show-inheritance": False}
numpydoc_show_class_members = False
numpydoc_validation_checks = set()
numpydoc_xref_param_type = False
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
suppress_warnings = ["myst.xref_missing", "myst.header", "config.cache"]

intersphinx_mapping = {}

# A broken cross-reference must fail the -W build (issue 11), so every reference is checked;
# names of other projects are not (the build is offline: no intersphinx inventories to check against).
nitpicky = True
nitpick_ignore_regex = [(r"py:(class|obj|func|meth|mod|exc|data|attr)",
                         r"(numpy|np|fractions|http|shapely|distributed|dask|sympy|sp|pathlib|collections|"
                         r"typing|matplotlib|pyarrow|socketserver|concurrent|json|io|os)(\..*)?")]
# subdiv.engine.fast's module docstring names its private kernel call, which is not documented
nitpick_ignore = [("py:func", "_program")]

plot_include_source = True
plot_html_show_source_link = False
plot_formats = [("png", 100)]

sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
    "show_memory": False,
}
