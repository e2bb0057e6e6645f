"""Sphinx configuration of gearoma's documentation site (`make docs`, docs/build.md "The documentation site").

The pages are the Markdown files of this folder (MyST), the notebooks of ``notebooks/`` executed at reduced size
(``GEAROMA_FAST=1``) by myst-nb, and an API reference written at build time from ``gearoma.__all__`` and the
``__all__`` of each public subpackage, so a name added to the package gets its page without editing this folder.
"""

from __future__ import annotations

import inspect
import os
import re
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

# The notebooks run at the size `make test` uses (a few minutes for all of them), single-threaded BLAS. Their
# kernels inherit this environment: the Makefile's MPLBACKEND=Agg would leave the figures out of the cells'
# outputs, so the kernels get the inline backend.
os.environ.setdefault("GEAROMA_FAST", "1")
os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

from reference import write_reference  # noqa: E402

import gearoma  # noqa: E402

project = "gearoma"
author = "The gearoma developers"
copyright = "the gearoma developers, MIT licence"
release = gearoma.__version__
version = release

extensions = [
    "myst_nb",  # Markdown pages (MyST) and executed notebooks
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]

root_doc = "index"
exclude_patterns = ["_build", "**/.ipynb_checkpoints", "jupyter_execute"]
templates_path = ["_templates"]
html_static_path = ["_static"]
html_theme = "furo"
html_title = f"gearoma {release}"
html_theme_options = {"navigation_with_keys": True}

# --- Markdown and notebooks (myst-nb) ---
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
nb_execution_mode = "cache"
nb_execution_cache_path = str(HERE / "_build" / ".jupyter_cache")
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

# --- API reference (autosummary over __all__, numpydoc docstrings) ---
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"  # numpydoc states the types and units in the parameter lists
autodoc_default_options = {"member-order": "bysource"}
numpydoc_show_class_members = False  # the class template lists the members
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# The docstrings write |x| for an absolute value (plain-text maths), which reST would read as a substitution:
# escape the bars outside inline literals and roles before numpydoc parses the docstring.
_BARS = re.compile(r"(``.*?``|`[^`]*`)|\|")


def _escape_bars(app, what, name, obj, options, lines):
    for i, line in enumerate(lines):
        if "|" in line:
            lines[i] = _BARS.sub(lambda m: m.group(1) or r"\|", line)


def _skip_fields(app, what, name, obj, skip, options):
    """A class's plain data members (dataclass fields) are described by its Attributes section: list them once."""
    if what == "class" and not (inspect.isroutine(obj) or inspect.isdatadescriptor(obj) or isinstance(obj, property)):
        return True
    return None


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars, priority=400)
    app.connect("autodoc-skip-member", _skip_fields)


# Pages written at build time (ignored by git): the notebooks copied in, and the reference index.
NOTEBOOKS = HERE / "notebooks"
if NOTEBOOKS.exists():
    shutil.rmtree(NOTEBOOKS)
NOTEBOOKS.mkdir()
for notebook in sorted((ROOT / "notebooks").glob("*.ipynb")):
    shutil.copy2(notebook, NOTEBOOKS / notebook.name)

write_reference(HERE / "reference", gearoma)
