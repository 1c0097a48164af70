#!/bin/sh
# Two builds of `driftwood` on the same window of a scene, back to back, several rounds: the
# way to compare programs on a host whose speed drifts by tens of per cent within minutes.
# The scene runs once to T0 with build A (its checkpoint is the common start); then each
# round resumes a copy of it to T1 with A and with B, in turn, and prints the wall time of
# each and the element sub-steps the run reports (counted from the start of the run); at the
# end the mean and the fastest of each build, and whether the two builds' last outputs hold
# the same bits (.venv's h5py).
#
#   sh scripts/ab_window.sh SCENE T0 T1 ROUNDS BUILD_A BUILD_B
#   e.g. sh scripts/ab_window.sh scenes/paper/meander_bar_trees.toml 220 250 4 \
#          /tmp/driftwood-old target/release/driftwood
#
# The runs use every core (RAYON_NUM_THREADS sets fewer); nothing else should run.
set -eu
[ $# -eq 6 ] || { sed -n '2,14p' "$0" >&2; exit 2; }
scene=$1 t0=$2 t1=$3 rounds=$4 a=$5 b=$6
for exe in "$a" "$b"; do
  [ -x "$exe" ] || { echo "ab_window.sh: $exe: not an executable" >&2; exit 2; }
done
case $rounds in '' | *[!0-9]*) echo "ab_window.sh: ROUNDS = $rounds: a count" >&2; exit 2 ;; esac
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$a" run "$scene" -q -o "$dir/start.h5" --set "time.end_s=$t0" > "$dir/start.log" 2>&1 ||
  { cat "$dir/start.log" >&2; exit 1; }
now() { date +%s.%N; }
: > "$dir/rounds.txt"
for r in $(seq "$rounds"); do
  for side in A B; do
    if [ $side = A ]; then exe=$a; else exe=$b; fi
    for ext in h5 xmf csv; do cp "$dir/start.$ext" "$dir/$side.$ext"; done
    s=$(now)
    "$exe" run "$scene" -q -o "$dir/$side.h5" --resume --set "time.end_s=$t1" \
      > "$dir/$side.log" 2>&1 || { cat "$dir/$side.log" >&2; exit 1; }
    e=$(now)
    steps=$(grep -o 'driftwood DEM [0-9.e+]* element sub-steps' "$dir/$side.log" | awk '{print $3}')
    echo "$r $side $e $s $steps" |
      awk '{printf "round %d %s %.2f s wall, %s element sub-steps\n", $1, $2, $3 - $4, $5}' |
      tee -a "$dir/rounds.txt"
  done
done
awk '/round/ {t = $4; n[$3]++; sum[$3] += t; if (!($3 in min) || t < min[$3]) min[$3] = t}
  END {for (s in n) printf "%s: mean %.2f s, fastest %.2f s over %d rounds\n", s, sum[s] / n[s], min[s], n[s]}' \
  "$dir/rounds.txt" | sort
py="$(dirname "$0")/../.venv/bin/python"
[ -x "$py" ] || py=python3
"$py" - "$dir/A.h5" "$dir/B.h5" 2>/dev/null <<'EOF' || echo "bits: not compared (no h5py)"
import sys
import h5py
import numpy as np
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
# /checkpoint holds the run's wall-clock timings (DemTimings) beside its state
names = []
a.visit(lambda n: names.append(n)
        if isinstance(a[n], h5py.Dataset) and not n.startswith("checkpoint") else None)
def bits(x):
    x = np.asarray(x)
    if x.dtype == object:  # strings
        return x.shape, list(x.ravel())
    return x.dtype.str, x.shape, x.tobytes()
differ = [n for n in names if n not in b or bits(a[n][()]) != bits(b[n][()])]
print(f"bits: {len(names)} datasets, {'the same' if not differ else 'differ: ' + ', '.join(differ[:8])}")
EOF
