# pre-commit runs the project's own targets, so a commit is checked exactly as CI checks it.
# Install once with `.venv/bin/pre-commit install`; `make fmt` fixes what `make lint` reports.
repos:
  - repo: local
    hooks:
      - id: lint
        name: make lint (rustfmt, clippy -D warnings, ruff, mypy, stubtest)
        entry: make lint
        language: system
        pass_filenames: false
        always_run: true
