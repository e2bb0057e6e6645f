"""The strategy table: every public name of gearoma (``gearoma.__all__``) → its entries, plus the families of
gearoma.io and of the command line. ``tests/test_fuzz_*.py`` run them under pytest; ``tests/fuzzing/run.py``
(``make fuzz``) runs each family in a child process.

A new public name needs an entry (``test_every_public_name_has_an_entry`` fails until it has one): add an
:class:`~fuzzing.core.Entry` to the ``ENTRIES`` dict of the area module it belongs to (``api_order``, ``api_modal``,
``api_model``, ``api_sim``, ``api_data``, ``api_misc``; a new area gets a module listed in ``AREAS``)."""

from __future__ import annotations

from . import api_data, api_misc, api_modal, api_model, api_order, api_sim, cli, files
from .core import Entry

AREAS = (api_order, api_modal, api_model, api_sim, api_data, api_misc)

#: Public name → its entries.
TABLE: dict[str, tuple[Entry, ...]] = {name: entries for area in AREAS for name, entries in area.ENTRIES.items()}

#: Every family of the fuzz table: the public names, the file formats, the command line.
FAMILIES: dict[str, tuple[Entry, ...]] = {**TABLE, **files.ENTRIES, **cli.ENTRIES}
