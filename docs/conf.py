"""Sphinx configuration of the flexmodal documentation site.

Build (warnings are errors): ``python -m sphinx -W -b html docs docs/_build/html``.
"""

import importlib.util
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path[:0] = [str(DOCS.parent), str(DOCS / "_ext")]  # the project (not installed) and our extensions

import flexmodal  # noqa: E402

project = "flexmodal"
author = "flexmodal contributors"
copyright = "flexmodal contributors"  # noqa: A001 - Sphinx's name
release = version = flexmodal.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "apigen",        # docs/_ext/apigen.py: api/<module>.rst from each module's __all__
    "exec_blocks",   # docs/_ext/exec_blocks.py: run every ```python block at build time
    "docstring_text",  # docs/_ext/docstring_text.py: |x| in plain-text docstrings; short references
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "_ext", "convergence/convergence_tables.md", "robustness/robustness_tables.md",
                    "**/README.md"]
nitpicky = True  # a reference to a project object that does not resolve is a warning (so an error)
# targets outside the project: no intersphinx (the build must not need the network)
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|scipy|control|sympy|sp|matplotlib|mpl|pandas|xarray|dask|numba|argparse)(\..*)?"),
    (r"py:.*", r"(collections\.abc|typing|types|pathlib|os|io|dataclasses|enum|concurrent|ast)(\..*)?"),
    (r"py:.*", r"(abc|csv|tomllib)(\..*)?"),
    (r"py:.*", r"(Path|PathLike|ndarray|NDArray|ArrayLike|Callable|Sequence|Mapping|Iterable|Iterator|Any)"),
]

# API reference
apigen_packages = ["flexmodal", "flexmodal.derivation", "flexmodal.verification", "flexmodal.benchmarks"]
# optional extras (numba: "fast", dask: "dask") are mocked when absent, so the docs extra alone builds
autodoc_mock_imports = [m for m in ("numba", "dask", "distributed") if importlib.util.find_spec(m) is None]
autodoc_member_order = "bysource"
autodoc_typehints = "none"              # types live in the numpydoc sections (with units)
autosummary_generate = False            # pages come from apigen, not from autosummary stubs
numpydoc_show_class_members = False     # autodoc ':members:' lists them once
numpydoc_class_members_toctree = False
# missing docstrings are checked by apigen (functions, classes, their methods and properties, and data
# by its "#:" comment), not by numpydoc's GL08, which reads a data object's type's docstring

# markdown; code without a language (docstring formulas, the data-path diagram) is not highlighted
highlight_language = "text"
smartquotes = False  # primes are derivatives (V_ob', d'), not apostrophes
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
suppress_warnings = []

html_theme = "alabaster"
html_title = f"flexmodal {release}"
html_static_path = []
html_theme_options = {"description": "Model, verify and control a PDE flexible-link manipulator",
                      "fixed_sidebar": True, "page_width": "1180px", "sidebar_width": "230px"}
