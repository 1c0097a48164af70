# driftwood — the two commands of the README (make run, make test), and what they need.
#
# The bundled HDF5 (hdf5-metno, feature "static") is built from source with cmake >= 3.26,
# which a fresh machine lacks: it comes from PyPI into the project-local virtualenv .venv,
# together with the Python packages the tests use (pandas, xarray and h5netcdf for outputs as
# labelled arrays, dask.distributed for the ensembles, matplotlib for driftwood.plot, mypy for
# the stub check). Nothing is installed system-wide.

VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
export PATH := $(CURDIR)/$(VENV)/bin:$(PATH)

.PHONY: run test build bench python paper paper-factors clean-venv

$(STAMP): Makefile
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet 'cmake>=3.26' numpy h5py pytest maturin pandas xarray h5netcdf 'dask[distributed]' matplotlib mypy
	touch $(STAMP)

build: $(STAMP)
	cargo build --release --workspace

# The main job: the paper's meandering channel with four piers and 100 logs (Fig. 3) to an
# HDF5 file (+ XDMF sidecar for ParaView). The flow-only meander is scenes/meander_channel.toml.
run: $(STAMP)
	cargo run --release -p driftcli -- run scenes/paper/meander_piers.toml -o meander_piers.h5

# The Python package, built by maturin into the workspace's target/ (HDF5 is built once and
# shared with the Rust tests). maturin sets the two PYO3_* variables for its own build; they are
# exported here too so that `cargo test` sees the same environment and does not rebuild pyo3,
# and crates/workspace-hack gives driftpy's build the workspace's features, so the wheel and
# the tests share every compiled dependency (scripts/check-features.sh says when they would not).
export CARGO_TARGET_DIR := $(CURDIR)/target
export PYO3_PYTHON := $(CURDIR)/$(PY)
export PYO3_ENVIRONMENT_SIGNATURE := $(shell python3 -c 'import sys, struct; print("%s-%d.%d-%dbit" % (sys.implementation.name, *sys.version_info[:2], struct.calcsize("P") * 8))')

# The whole test suite: the Python package first (importable before the long Rust tests run;
# the Rust tests reuse every crate it compiled), then the Rust unit, validation and CLI tests,
# then the pytest suite. (Compiling every test first and the package after gains nothing:
# driftcore's library and its test harness already share both cores, and the package's
# cdylib then compiles and links alone at the end, ~100 s in a fresh-clone run.)
test: python
	cargo test --release --workspace --no-fail-fast
	$(VENV)/bin/pytest tests/python -q

# The Python package alone, installed into .venv.
python: $(STAMP)
	sh scripts/check-features.sh
	$(PY) -m pip install --quiet ./crates/driftpy

bench: $(STAMP)
	cargo bench

# Shimizu & Osada (2008) §3 reproduced (docs/paper.md), the whole study: the four paper
# scenes and their figures in docs/figures/, branches against no branches and the two meanders
# over PAPER_SEEDS seeds, the straight scenes with the logs released along the flow, the
# inner-bank variants of the meander and the factor study (paper-factors); the wall time of it
# all at the end. PAPER_SET adds --set overrides to every run (e.g. PAPER_SET="--set time.end_s=120").
PAPER_OUT ?= paper_runs
PAPER_SEEDS ?= 10
PAPER_SET ?=
DRIFTWOOD := target/release/driftwood
paper: $(STAMP)
	mkdir -p $(PAPER_OUT) docs/figures
	date +%s > $(PAPER_OUT)/.started
	cargo build --release -p driftcli
	for s in meander_piers meander_bar_trees straight_piers_branches straight_piers_no_branches; do \
	  $(DRIFTWOOD) run scenes/paper/$$s.toml -o $(PAPER_OUT)/$$s.h5 -q $(PAPER_SET) || exit 1; done
	$(DRIFTWOOD) plot plan $(PAPER_OUT)/meander_piers.h5 --time 120 --time 240 --time 360 --field speed -o docs/figures/fig3_meander_piers.png
	$(DRIFTWOOD) plot plan $(PAPER_OUT)/meander_bar_trees.h5 --time 120 --time 240 --time 360 --field depth -o docs/figures/fig4_meander_bar_trees.png
	$(DRIFTWOOD) plot plan $(PAPER_OUT)/straight_piers_branches.h5 --time 60 --time 120 --time 180 --field speed -o docs/figures/fig6_with_branches.png
	$(DRIFTWOOD) plot plan $(PAPER_OUT)/straight_piers_no_branches.h5 --time 60 --time 120 --time 180 --field speed -o docs/figures/fig6_without_branches.png
	$(DRIFTWOOD) plot accumulation $(PAPER_OUT)/straight_piers_branches.h5 $(PAPER_OUT)/straight_piers_no_branches.h5 --label "with branches" --label "without branches" -o docs/figures/fig7_accumulation.png
	$(DRIFTWOOD) plot profile $(PAPER_OUT)/straight_piers_branches.h5 $(PAPER_OUT)/straight_piers_no_branches.h5 --label "with branches" --label "without branches" --rise -o docs/figures/fig8_backwater.png
	$(DRIFTWOOD) compare scenes/paper/straight_piers_branches.toml scenes/paper/straight_piers_no_branches.toml --seeds $(PAPER_SEEDS) $(PAPER_SET) -o $(PAPER_OUT)/compare_branches.csv
	$(DRIFTWOOD) compare scenes/paper/meander_piers.toml scenes/paper/meander_bar_trees.toml --seeds $(PAPER_SEEDS) $(PAPER_SET) -o $(PAPER_OUT)/compare_meanders.csv
	$(DRIFTWOOD) compare scenes/paper/straight_piers_branches.toml scenes/paper/straight_piers_no_branches.toml --seeds $(PAPER_SEEDS) --set 'driftwood.supply[0].orientation="along_flow"' $(PAPER_SET) -o $(PAPER_OUT)/compare_branches_along_flow.csv
	$(MAKE) python
	sh scripts/inner_bank_variants.sh $(PAPER_OUT) $(DRIFTWOOD) $(PY) $(PAPER_SET)
	$(PY) scripts/paper_factors.py --seeds $(PAPER_SEEDS) --scale $(PAPER_SCALE) --out $(PAPER_OUT)
	@echo "make paper: the whole study took $$(( $$(date +%s) - $$(cat $(PAPER_OUT)/.started) )) s wall"

# Which of the paper's open choices move the branched / plain ratio of Fig. 7 (docs/paper.md): the
# straight scenes at the paper's choices and with one factor changed at a time, PAPER_SEEDS seeds
# a level and kind; PAPER_SCALE=full for the paper's whole scene (reduced: tests/paper_scenes.rs).
PAPER_SCALE ?= reduced
paper-factors: python
	$(PY) scripts/paper_factors.py --seeds $(PAPER_SEEDS) --scale $(PAPER_SCALE) --out $(PAPER_OUT)

clean-venv:
	rm -rf $(VENV)
