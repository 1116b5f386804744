"""Sphinx configuration of the documentation site (`make site`: HTML in build/site/).

The pages are the Markdown files of docs/ (MyST), the demos are the jupytext percent scripts of
demos/ (docs/demos is a link to it), executed at every build by myst-nb, and the API reference
is autodoc of ``vfurrow_fenicsx.api``.
"""

from __future__ import annotations

import re

from docutils import nodes
from sphinx import addnodes

import vfurrow_fenicsx

project = "vfurrow_fenicsx"
author = "The vfurrow_fenicsx developers"
copyright = "the vfurrow_fenicsx developers, MIT licence"
release = version = vfurrow_fenicsx.__version__

extensions = ["myst_nb", "sphinx.ext.autodoc"]
exclude_patterns = ["conf.py", "_build", "**/__pycache__", "**/.ipynb_checkpoints"]

# MyST: `[text](page.md#a-heading)` links to the headings of levels 1 to 3, as GitHub names them
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]

# The demos: percent scripts read by jupytext, executed afresh at every build (never from a
# cache), each in a temporary folder (what it writes goes nowhere in the repository); an
# error in a cell fails the build.
nb_custom_formats = {".py": ["jupytext.reads", {"fmt": "py:percent"}]}
nb_execution_mode = "force"
nb_execution_in_temp = True
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True}

html_theme = "furo"
html_title = f"vfurrow_fenicsx {release}"
html_static_path: list[str] = []

# --------------------------------------------------------------------------- repository paths
# The pages name one another as repository paths in code, `docs/accuracy.md` or
# `demos/embryo_3d.py` (as they read in a checkout). A code literal that names a page of the
# site becomes a link to it (a Markdown link to a demo would not do: MyST follows the docs/demos
# link out of docs/ and finds no page there); any other
# repository path (`bench/README.md`, `configs/alpha4.yaml`) stays literal text: the site has
# no repository browser to link to, and the path is where the file is in a checkout.
PAGE = re.compile(r"docs/(?P<page>[\w/-]+)\.md|(?P<demo>demos/[\w-]+)\.py")


def _inside_a_link(node: nodes.Node) -> bool:
    parent = node.parent
    while parent is not None:
        if isinstance(parent, (nodes.reference, addnodes.pending_xref)):
            return True
        parent = parent.parent
    return False


def link_page_paths(app, doctree: nodes.document) -> None:
    found = app.env.found_docs
    for literal in list(doctree.findall(nodes.literal)):
        match = PAGE.fullmatch(literal.astext())
        docname = match and (match["page"] or match["demo"])
        if not docname or docname not in found or _inside_a_link(literal):
            continue
        xref = addnodes.pending_xref("", refdomain="std", reftype="doc", reftarget="/" + docname, refexplicit=True,
                                     refdoc=app.env.docname)
        literal.replace_self(xref)
        xref += literal


def setup(app):
    app.connect("doctree-read", link_page_paths)
    return {"parallel_read_safe": True}
