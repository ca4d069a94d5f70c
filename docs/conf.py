"""Sphinx configuration of the pendular documentation (``bash scripts/build_docs.sh``).

Markdown pages through MyST, the API reference from the docstrings (autodoc with
napoleon), the tutorials in ``examples/`` run by sphinx-gallery at every build
(``PENDULAR_DOCS_QUICK=1`` shortens the long ones), the Rust core's rustdoc copied
under ``rust/`` when ``_rustdoc/`` exists (the build script makes it).
"""

import os
from pathlib import Path

import pendular

HERE = Path(__file__).resolve().parent

project = "pendular"
author = "the pendular developers"
copyright = "the pendular developers, MIT OR Apache-2.0"
release = version = pendular.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
# reproduction_notes.md is the source of the report's discussion, not a page.
exclude_patterns = ["_build", "_rustdoc", "reproduction_notes.md", "examples/README.rst"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "description"
napoleon_google_docstring = True
napoleon_numpy_docstring = False

sphinx_gallery_conf = {
    "examples_dirs": ["examples"],
    "gallery_dirs": ["tutorials"],
    "filename_pattern": r"/tutorial_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "matplotlib_animations": False,
    "reset_modules": ("matplotlib",),
}
os.environ.setdefault("MPLBACKEND", "agg")

html_theme = "alabaster"
html_title = f"pendular {release}"
html_static_path = []
html_extra_path = [str(HERE / "_rustdoc")] if (HERE / "_rustdoc").is_dir() else []
