"""Sphinx configuration of railvib's documentation.

Build: ``python -m pip install -e ".[docs]" && python -m sphinx -W -b html docs docs/_build/html``
(warnings are errors; CI runs it, ``.ci/run``). The pages that list the command line's options,
the FMUs' variables, the model files' keys and the API are written by ``docs/tables.py`` from
the code's own declarations before the sources are read, so they cannot drift.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

import tables  # noqa: E402  (docs/tables.py)

import railvib  # noqa: E402

tables.write_all()

project = "railvib"
author = "railvib contributors"
copyright = "2026, railvib contributors"
release = railvib.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = [
    "_build",
    "_generated",  # written by docs/tables.py, included by the pages
    "figures/*.csv",
    "**/README.md",  # docs/figures/README.md is included by the gallery page
]

myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]

autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the NumPy-style docstrings state types and units
autodoc_default_options = {"show-inheritance": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

html_theme = "pydata_sphinx_theme"
html_title = f"railvib {release}"
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": [],
}
# The top-level pages have no section to navigate: no left sidebar there (wider tables).
_TOP_PAGES = ("index", "getting_started", "models", "model_keys", "api", "cli", "performance")
html_sidebars = {"**": ["sidebar-nav-bs"], **{page: [] for page in _TOP_PAGES}}
html_sidebars.update({page: [] for page in ("resources", "architecture", "changelog")})
html_static_path = ["_static"]
html_css_files = ["custom.css"]
