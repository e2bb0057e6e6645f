"""Checks of the documentation site against the package (docs/build.md "The documentation site").

    python docs/check_site.py pages [HTML_DIR]   every public name has its page in the built HTML (exit 1 if not)
    python docs/check_site.py examples           every public function and class has an Examples section (exit 1
                                                 if not, listing those without one)

The public names are those of the API reference (docs/reference.py: ``gearoma.__all__`` and the ``__all__`` of
each public subpackage), so a name added to the package is checked without editing this file.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from reference import page_name, public_names  # noqa: E402

import gearoma  # noqa: E402

# A numpydoc section header: the title on one line, a line of dashes under it.
EXAMPLES = re.compile(r"^\s*Examples\s*\n\s*-{3,}\s*$", re.MULTILINE)


def missing_pages(html: Path) -> list[str]:
    """The public names without ``reference/generated/<namespace>.<name>.html`` under `html`."""
    return [
        f"{ns}.{name}"
        for ns, name in public_names(gearoma)
        if not (html / "reference" / f"{page_name(ns, name)}.html").is_file()
    ]


def missing_examples() -> list[str]:
    """The public functions and classes whose docstring has no numpydoc ``Examples`` section (data are skipped)."""
    missing = []
    for ns, name in public_names(gearoma):
        obj = getattr(importlib.import_module(ns), name)
        if not (inspect.isclass(obj) or inspect.isroutine(obj)):
            continue
        if not EXAMPLES.search(inspect.getdoc(obj) or ""):
            missing.append(f"{ns}.{name}")
    return missing


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="check", required=True)
    pages = sub.add_parser("pages", help="every public name has an HTML page")
    pages.add_argument("html", nargs="?", type=Path, default=HERE / "_build" / "html")
    sub.add_parser("examples", help="every public function and class has an Examples section")
    args = parser.parse_args(argv)
    total = len(public_names(gearoma))
    if args.check == "pages":
        if not (args.html / "index.html").is_file():
            print(f"html: no built site at {args.html} (run `make docs`)")
            return 1
        missing = missing_pages(args.html)
        print(f"{total - len(missing)} of {total} public names have a page in {args.html}")
        for name in missing:
            print(f"  missing page: {name}")
        return 1 if missing else 0
    missing = missing_examples()
    if not missing:
        print(f"every public function and class has an Examples section ({total} public names)")
        return 0
    print(f"{len(missing)} public functions and classes without an Examples section (of {total} public names):")
    for name in missing:
        print(f"  {name}")
    return 1


if __name__ == "__main__":
    sys.exit(main())
