# gearoma: `make demo`, `make test`, `make lint`, `make fmt`, `make fuzz`, `make docs`, `make bench`, `make wheel`,
# `make sdist`, `make check-dist`. Everything runs in the virtual environment .venv, created on first use from the
# machine's python3.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check -q
# BLAS threading collapses on a busy 2-core machine; the NumPy/SciPy references run single-threaded.
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1
export MPLBACKEND := Agg
# One build of the dependency tree: `cargo test` runs with maturin's profile, features and PyO3 environment (the
# variables maturin sets for `maturin develop`), so it reuses the extension's dependencies (docs/build.md).
CARGO_FLAGS := --release --features python
CARGO_ENV = PYO3_PYTHON=$(abspath $(PY)) PYTHON_SYS_EXECUTABLE=$(abspath $(PY)) PYO3_BUILD_EXTENSION_MODULE=1 \
	PYO3_CONFIG_FILE=$(firstword $(wildcard $(CURDIR)/target/maturin/pyo3-config-*.txt)) \
	PYO3_ENVIRONMENT_SIGNATURE=$(shell $(PY) -c 'import platform, sys; v = sys.version_info; \
	print(f"{sys.implementation.name}-{v[0]}.{v[1]}-{platform.architecture()[0]}")')
PY_SOURCES := python tests benchmarks examples notebooks $(wildcard docs/*.py) scripts
# clippy's check build shares nothing with the release build but build scripts and proc macros (a check build
# emits metadata, not code), so it has its own target dir: cargo locks a target dir for a whole invocation, and in
# one dir clippy would wait for maturin's build instead of running beside it. It needs no venv (any python3 serves
# pyo3's build script), so `make test` starts it first, while pip installs the extras.
LINT_CARGO_ENV := CARGO_TARGET_DIR=$(CURDIR)/target/lint \
	PYO3_PYTHON=$(shell $(PYTHON) -c "import sys; print(sys.executable)")
# pytest-xdist: one worker per core; a whole file per worker (--dist loadfile), so a module-scoped study or Dask
# cluster is computed once, not once per worker.
PYTEST_PARALLEL := -n auto --dist loadfile

.PHONY: demo test test-rust test-python lint lint-rust lint-python fmt fuzz docs check-examples bench wheel sdist check-dist develop develop-test clean

$(VENV)/.created:
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --upgrade pip "maturin>=1.16,<2"
	touch $@

# Core install (numpy, matplotlib, tqdm) with the extension compiled in release mode.
develop: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet

# The same plus the io, test and dev extras (pyuff, npTDMS; pytest, pytest-xdist, hypothesis, scipy, nbmake,
# dask; ruff, mypy).
develop-test: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet --extras io,test,dev

demo: develop
	$(PY) -m gearoma paper --out results/paper

test-rust: develop-test
	$(CARGO_ENV) cargo test $(CARGO_FLAGS) --lib

# The test suite, the notebooks, and the Examples of the docstrings as doctests.
test-python: develop-test
	GEAROMA_FAST=1 $(PY) -m pytest -q $(PYTEST_PARALLEL) tests $(if $(wildcard notebooks/*.ipynb),--nbmake notebooks)
	GEAROMA_FAST=1 $(PY) -m pytest -q --doctest-modules python/gearoma

# The four parts two at a time (a sub-make with -j2, each part's output printed whole when it ends): on 2 cores
# the serial stretches of one part (pip, build scripts, a crate's front end, linking, a lone test) leave a core to
# another. lint-rust (clippy) starts at once, beside the venv and develop-test; then the longest part first.
test:
	$(MAKE) --no-print-directory -j2 --output-sync=target lint-rust test-python test-rust lint-python

# Format check, clippy with warnings as errors, ruff, mypy on the package, and the stubs against the extension.
lint: lint-rust lint-python

lint-rust:
	cargo fmt --check
	$(LINT_CARGO_ENV) cargo clippy $(CARGO_FLAGS) --all-targets -- -D warnings

lint-python: develop-test
	$(VENV)/bin/ruff check $(PY_SOURCES)
	$(VENV)/bin/ruff format --check $(PY_SOURCES)
	$(VENV)/bin/mypy
	$(PY) -m mypy.stubtest gearoma._core

fmt: $(VENV)/.created
	cargo fmt
	$(VENV)/bin/ruff check --fix $(PY_SOURCES)
	$(VENV)/bin/ruff format $(PY_SOURCES)

# The property-based suite (tests/fuzzing) ten times longer than in `make test`, each family in a child process
# so that an abort or a hang is counted; prints the totals table and writes it with the findings to results/.
fuzz: develop-test
	GEAROMA_FAST=1 $(PY) tests/fuzzing/run.py --scale 10 --out results/fuzz.md

bench: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet --extras io,test,dev,bench
	$(PY) benchmarks/run.py --out benchmarks/RESULTS.md

# The site (Sphinx + myst-nb + numpydoc, warnings as errors; notebooks executed at reduced size, cached in
# docs/_build/.jupyter_cache), then a page for every public name and an Examples section in every public docstring.
docs: $(VENV)/.created
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet --extras io,test,dev,docs
	GEAROMA_FAST=1 $(PY) -m sphinx -W --keep-going -q -b html docs docs/_build/html
	$(PY) docs/check_site.py pages docs/_build/html
	$(PY) docs/check_site.py examples

check-examples: develop-test
	$(PY) docs/check_site.py examples

# A portable wheel: manylinux2014 (glibc 2.17) through zig as the linker, abi3 (one wheel for CPython >= 3.9),
# with the dist profile (thin LTO). The sdist builds with any Rust >= the crate's rust-version.
wheel: $(VENV)/.created
	$(PIP) install "ziglang>=0.13"
	PATH=$(abspath $(VENV))/bin:$$PATH VIRTUAL_ENV=$(abspath $(VENV)) \
		$(VENV)/bin/maturin build --profile dist --zig --compatibility manylinux2014 --out target/wheels

sdist: $(VENV)/.created
	$(VENV)/bin/maturin sdist --out target/wheels

# Installs the wheel and the sdist each into a fresh venv and runs the README's first script there.
check-dist: wheel sdist
	$(PY) scripts/check_dist.py target/wheels

clean:
	rm -rf target $(VENV) results python/gearoma/*.so
