# gearoma: `make demo`, `make test`, `make lint`, `make fmt`, `make bench`, `make wheel`. Everything runs in the
# virtual environment .venv, created on first use from the machine's python3.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check -q
# BLAS threading collapses on a busy 2-core machine; the NumPy/SciPy references run single-threaded.
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1
export MPLBACKEND := Agg
# One build of the dependency tree: `cargo test`, `cargo clippy` and maturin use the same profile, the same
# features and the same interpreter, so each artifact is compiled once and shared (see DEVELOPING.md).
export PYO3_PYTHON := $(abspath $(VENV))/bin/python
CARGO_FLAGS := --release --features python
PY_SOURCES := python tests benchmarks examples notebooks

.PHONY: demo test test-rust test-python lint fmt bench wheel develop develop-test clean

$(VENV)/.created:
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --upgrade pip "maturin>=1.16,<2"
	touch $@

# Core install (numpy, matplotlib, tqdm) with the extension compiled in release mode.
develop: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet

# The same plus the io, test and dev extras (pyuff, npTDMS; pytest, hypothesis, scipy, nbmake; ruff, mypy).
develop-test: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet --extras io,test,dev

demo: develop
	$(PY) -m gearoma paper --out results/paper

test-rust: $(VENV)/.created
	cargo test $(CARGO_FLAGS) --lib

test-python: develop-test
	GEAROMA_FAST=1 $(PY) -m pytest -q tests $(if $(wildcard notebooks/*.ipynb),--nbmake notebooks)

test: lint test-rust test-python

# Format check, clippy with warnings as errors, ruff, mypy on the package, and the stubs against the extension.
lint: develop-test
	cargo fmt --check
	cargo clippy $(CARGO_FLAGS) --all-targets -- -D warnings
	$(VENV)/bin/ruff check $(PY_SOURCES)
	$(VENV)/bin/ruff format --check $(PY_SOURCES)
	$(VENV)/bin/mypy
	$(PY) -m mypy.stubtest gearoma._core

fmt: $(VENV)/.created
	cargo fmt
	$(VENV)/bin/ruff check --fix $(PY_SOURCES)
	$(VENV)/bin/ruff format $(PY_SOURCES)

bench: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet --extras io,test,dev,bench
	$(PY) benchmarks/run.py --out benchmarks/RESULTS.md

wheel: $(VENV)/.created
	$(VENV)/bin/maturin build --release --out target/wheels

clean:
	rm -rf target $(VENV) results python/gearoma/*.so
