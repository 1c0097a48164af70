#!/bin/sh
# Scaling benchmarks: cost per step against cells (flow) and elements (DEM), 1 and 2 threads,
# memory per cell and element; CSV, fitted exponents (markdown on stdout) and the log-log
# figure. DRIFTWOOD_BENCH_MILLION=1 adds the 10^6 cases.
#
#   sh scripts/scaling.sh [CSV] [PNG]     # defaults target/scaling.csv docs/figures/scaling.png
set -e
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"   # cmake for the bundled HDF5 (see the Makefile)
csv="${1:-target/scaling.csv}"
png="${2:-docs/figures/scaling.png}"
DRIFTWOOD_SCALING_CSV="$PWD/$csv" cargo bench --bench scaling
cargo run --release -q -p driftplot --example scaling_plot -- "$csv" "$png"
