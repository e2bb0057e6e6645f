"""The API reference, written at build time from ``__all__`` (docs/conf.py), and the list of its pages.

`public_names()` is the single list of what the reference documents: every name of ``gearoma.__all__``, then,
for each public subpackage that declares ``__all__`` (``gearoma.io``, ``gearoma.study``, ...), its names that
are not already re-exported by ``gearoma`` itself. `write_reference` groups the names by the module that defines
them and writes one autosummary table per group; autosummary then writes one page per name.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from pathlib import Path
from types import ModuleType

# Groups in the order of the workflow (model → run-up → order tracking → OBMA → study → measured data); a module
# not listed here comes after them, in alphabetical order.
WORKFLOW = [
    "gearoma.model",
    "gearoma.sim",
    "gearoma.spectral",
    "gearoma._spectrogram",
    "gearoma.order",
    "gearoma.modal",
    "gearoma.study",
    "gearoma.calibration",
    "gearoma.sensitivity",
    "gearoma.analysis",
    "gearoma.recording",
    "gearoma.io",
]
TITLES = {"gearoma._spectrogram": "gearoma.spectral", "gearoma._core": "gearoma", "builtins": "gearoma"}


def subpackages(package: ModuleType) -> list[ModuleType]:
    """The public subpackages of `package` (no leading underscore) that declare ``__all__``."""
    found = []
    for info in pkgutil.iter_modules(package.__path__):
        if info.ispkg and not info.name.startswith("_"):
            module = importlib.import_module(f"{package.__name__}.{info.name}")
            if hasattr(module, "__all__"):
                found.append(module)
    return found


def public_names(package: ModuleType) -> list[tuple[str, str]]:
    """``(namespace, name)`` for every documented name: ``("gearoma", "Bench")``, ``("gearoma.io", "read_uff")``."""
    names = [(package.__name__, name) for name in package.__all__]
    top = {id(getattr(package, name)) for name in package.__all__}
    for sub in subpackages(package):
        names += [(sub.__name__, n) for n in sub.__all__ if id(getattr(sub, n)) not in top]
    return names


def page_name(namespace: str, name: str) -> str:
    """The page autosummary writes for a name, relative to the reference folder."""
    return f"generated/{namespace}.{name}"


def defining_module(namespace: str, obj: object) -> str:
    """The module a name's group is titled by: where a class or function is defined, else its namespace."""
    module = getattr(obj, "__module__", None) if (inspect.isclass(obj) or callable(obj)) else None
    if not isinstance(module, str) or not module.startswith(namespace.split(".")[0]):
        return namespace
    module = TITLES.get(module, module)
    # A subpackage's own modules are one group (gearoma.study.paper → gearoma.study).
    for group in WORKFLOW:
        if module.startswith(group + "."):
            return group
    return module


def group_title(module: str) -> tuple[str, str]:
    """A group's heading and the sentence under it, from the module docstring's first paragraph: ``"The bench
    model: the seed's ..."`` gives ``"The bench model (gearoma.model)"`` and ``"The seed's ..."``."""
    try:
        doc = inspect.getdoc(importlib.import_module(module)) or ""
    except ImportError:
        doc = ""
    first = doc.split("\n\n")[0].replace("\n", " ").strip()
    if module == "gearoma" or not first:
        return f"Package level ({module})", ""
    head, _, rest = first.partition(": ")
    rest = rest[:1].upper() + rest[1:]
    return (f"{head} ({module})", rest) if rest and len(head) < 60 else (module, first)


def write_reference(folder: Path, package: ModuleType) -> list[tuple[str, str]]:
    """Write ``folder/index.rst`` (the reference's landing page) and return the names it lists."""
    names = public_names(package)
    groups: dict[str, list[tuple[str, str]]] = {}
    for namespace, name in names:
        obj = getattr(importlib.import_module(namespace), name)
        groups.setdefault(defining_module(namespace, obj), []).append((namespace, name))
    order = sorted(groups, key=lambda m: (WORKFLOW.index(m) if m in WORKFLOW else len(WORKFLOW), m))
    lines = [
        "API reference",
        "=============",
        "",
        "Every public name of ``gearoma`` (its ``__all__``) and of its public subpackages, grouped by the module",
        "that defines it, in the order of the workflow. The page of each name is its numpydoc docstring: parameters",
        "with units, what is returned, the errors raised and an example. The conventions they share (units, array",
        "layout, keyword options, errors, threads) are in :doc:`../api`.",
        "",
    ]
    for module in order:
        title, summary = group_title(module)
        lines += [title, "-" * len(title), ""] + ([summary, ""] if summary else [])
        for namespace in dict.fromkeys(ns for ns, _ in groups[module]):
            lines += [f".. currentmodule:: {namespace}", "", ".. autosummary::", "   :toctree: generated", ""]
            lines += [f"   {name}" for ns, name in groups[module] if ns == namespace]
            lines.append("")
    folder.mkdir(exist_ok=True)
    text = "\n".join(lines)
    target = folder / "index.rst"
    if not target.exists() or target.read_text() != text:  # unchanged pages are not rebuilt
        target.write_text(text)
    return names
