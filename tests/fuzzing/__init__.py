"""The property-based suite's strategy table and machinery (see ``table.py``); run by ``tests/test_fuzz_*.py`` under
pytest and by ``run.py`` (``make fuzz``)."""
