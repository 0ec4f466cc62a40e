"""Sphinx configuration of the tandem-ride documentation (``make docs``)."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the checkout's model/, also without an install
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

project = "tandem-ride"
author = "the tandem-ride authors"
copyright = "2026, the tandem-ride authors"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
    "data_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "_ext", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints"]

# the API reference: numpydoc renders the docstrings; members are listed on the pages themselves
autodoc_default_options = {"members": False}
autodoc_typehints = "none"  # the numpydoc "Parameters" sections carry the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# the teaching notebook runs on every build, so a broken cell fails `make docs`
nb_execution_mode = "force"
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

html_theme = "pydata_sphinx_theme"
html_title = "tandem-ride"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_context = {"default_mode": "light"}

# HoloViews' and Panel's notebook outputs carry, beside the text/html and JavaScript a static page
# renders, mime types of their own for a live kernel; myst-nb warns of each of those and only those
suppress_warnings = ["mystnb.unknown_mime_type"]
