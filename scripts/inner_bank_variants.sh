#!/bin/sh
# The inner-bank variants of docs/paper.md ("The inner-bank lump, measured"): the paper's
# meander with piers for its first 200 s, seed 1, once as the paper has it and once with each
# candidate cause, then scripts/inner_bank.py over the six runs (docs/figures/inner_bank.png).
#
#   sh scripts/inner_bank_variants.sh OUT_DIR DRIFTWOOD PYTHON [--set K=V ...]
set -e
if [ $# -lt 3 ]; then
  echo "usage: sh scripts/inner_bank_variants.sh OUT_DIR DRIFTWOOD PYTHON [--set K=V ...]" >&2
  exit 2
fi
out=$1
dw=$2
py=$3
shift 3
scene=scenes/paper/meander_piers.toml
mkdir -p "$out"
run() { # name, then --set arguments
  name=$1; shift
  "$dw" run "$scene" -o "$out/inner_$name.h5" -q --set time.end_s=200 "$@"
}
run paper "$@"
run surface --set 'dem.floating_velocity="surface"' "$@"
run slope --set dem.surface_slope_force=true "$@"
run four --set 'dem.floating_velocity="surface"' --set dem.surface_slope_force=true \
  --set dem.fluid_acceleration_force=true --set 'dem.drag="normal_axial"' "$@"
run left --set 'driftwood.supply[0].n_from_m=2.0' "$@"
run right --set 'driftwood.supply[0].n_to_m=-2.0' "$@"
"$py" scripts/inner_bank.py "$out"/inner_paper.h5 "$out"/inner_surface.h5 "$out"/inner_slope.h5 \
  "$out"/inner_four.h5 "$out"/inner_left.h5 "$out"/inner_right.h5 \
  --label "the paper's forces" --label "surface velocity" --label "surface-slope force" \
  --label "all four forces" --label "lump on the left half" --label "lump on the right half" \
  -o docs/figures/inner_bank.png
