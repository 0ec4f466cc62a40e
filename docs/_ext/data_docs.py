"""Sphinx extension: the API page of a constant that ``model`` re-exports shows its own ``#:`` comment.

autodoc looks for a constant's doc comment in the module it is documented in
(``model``, the package) and otherwise shows the docstring of the value's type
("Built-in immutable sequence...").  The comment is where the constant is
defined, in one of ``model``'s modules: :func:`data_doc` finds it there.
"""

from __future__ import annotations

import functools
import importlib
import pkgutil

from sphinx.pycode import ModuleAnalyzer


@functools.cache
def _module_comments(package: str = "model") -> dict[str, dict[str, list[str]]]:
    """``{module: {name: comment lines}}`` of every module of ``package`` (private ones too)."""
    found = {}
    for info in pkgutil.iter_modules(importlib.import_module(package).__path__):
        if info.name == "__main__":  # running it is the command line
            continue
        name = f"{package}.{info.name}"
        try:
            docs = ModuleAnalyzer.for_module(name).find_attr_docs()
        except Exception:  # a compiled or unreadable module has no comments to give
            continue
        found[name] = {attr: list(lines) for (scope, attr), lines in docs.items() if scope == ""}
    return found


def data_doc(qualified: str) -> list[str]:
    """The ``#:`` comment (or docstring after the assignment) of a constant ``model.NAME``; [] if it has none."""
    package, _, name = qualified.rpartition(".")
    value = getattr(importlib.import_module(package), name)
    for module_name, comments in _module_comments(package).items():
        module = importlib.import_module(module_name)
        if name in comments and getattr(module, name, None) is value:
            return list(comments[name])
    return []


def _replace_type_docstring(app, what, name, obj, options, lines):
    if what == "data" and name.startswith("model.") and name.count(".") == 1:
        lines[:] = data_doc(name)


def setup(app):
    app.connect("autodoc-process-docstring", _replace_type_docstring)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
