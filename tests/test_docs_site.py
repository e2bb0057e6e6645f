"""The documentation site's checks (docs/check_site.py, docs/reference.py): a page per public name, Examples found."""

import sys
from pathlib import Path

import pytest

import gearoma

DOCS = Path(__file__).resolve().parent.parent / "docs"
sys.path.insert(0, str(DOCS))

import check_site  # noqa: E402
import reference  # noqa: E402


def test_reference_lists_every_public_name_once():
    names = reference.public_names(gearoma)
    assert len(names) == len(set(names))
    assert {n for ns, n in names if ns == "gearoma"} == set(gearoma.__all__)
    # A subpackage's name that gearoma re-exports is documented once, under gearoma.
    assert ("gearoma.study", "paper_study") not in names
    assert ("gearoma.io", "read_uff") in names


def test_missing_pages_names_exactly_the_absent_page(tmp_path):
    names = reference.public_names(gearoma)
    (tmp_path / "reference" / "generated").mkdir(parents=True)
    for ns, name in names[1:]:
        (tmp_path / "reference" / f"{reference.page_name(ns, name)}.html").write_text("")
    ns, name = names[0]
    assert check_site.missing_pages(tmp_path) == [f"{ns}.{name}"]


@pytest.mark.parametrize(
    ("doc", "found"),
    [
        ("Summary.\n\nExamples\n--------\n>>> 1 + 1\n2\n", True),
        ("Summary.\n\n    Examples\n    --------\n    >>> 1\n    1\n", True),
        ("Summary; the Examples of the docs.\n\nNotes\n-----\nNone.\n", False),
        ("Summary.\n\nExamples\n\n", False),
    ],
)
def test_examples_section_is_the_numpydoc_header(doc, found):
    assert bool(check_site.EXAMPLES.search(doc)) is found


def test_names_with_examples_are_not_listed():
    missing = check_site.missing_examples()
    assert "gearoma.Bench" not in missing and "gearoma.spectrogram" not in missing
    assert "gearoma.__version__" not in missing  # data, not a function or class


def test_the_examples_check_fails_while_a_public_name_lacks_examples(monkeypatch, capsys):
    monkeypatch.setattr(check_site, "missing_examples", lambda: ["gearoma.simulate_runup"])
    assert check_site.main(["examples"]) == 1
    assert "gearoma.simulate_runup" in capsys.readouterr().out
    monkeypatch.setattr(check_site, "missing_examples", lambda: [])
    assert check_site.main(["examples"]) == 0
