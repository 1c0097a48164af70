#!/bin/sh
# The coupled-speed aims (docs/performance.md) as whole runs of two builds of `driftwood` in
# turn: the host's speed drifts by tens of per cent within minutes and by two to three times
# between its states, so a program is judged against a reference run beside it, not against a
# number from another day. Each round runs every scene with A then B, the next round B then
# A; each run prints its run part (wall after the spin-up) and that per simulated second,
# and at the end each scene's mean and fastest per build and the ratio of B's mean to A's.
# Each build reads the scenes of its own checkout (a scene file may name keys an older
# build does not know).
#
#   sh scripts/aims_in_turn.sh ROUNDS BUILD_A CHECKOUT_A BUILD_B CHECKOUT_B [SCENE ...]
#   e.g. sh scripts/aims_in_turn.sh 2 /tmp/old/target/release/driftwood /tmp/old \
#          target/release/driftwood . scenes/paper/meander_piers.toml
#
# SCENE paths are relative to the checkouts; by default the four paper scenes and
# scenes/ensemble/pier_pair.toml (whose aim is the run part, ≤ 1 s; the others' is per
# simulated second). The runs use every core (RAYON_NUM_THREADS sets fewer); nothing else
# should run.
set -eu
[ $# -ge 5 ] || { sed -n '2,18p' "$0" >&2; exit 2; }
rounds=$1 a=$2 dir_a=$3 b=$4 dir_b=$5
shift 5
case $rounds in '' | *[!0-9]*) echo "aims_in_turn.sh: ROUNDS = $rounds: a count" >&2; exit 2 ;; esac
for exe in "$a" "$b"; do
  [ -x "$exe" ] || { echo "aims_in_turn.sh: $exe: not an executable" >&2; exit 2; }
done
if [ $# -eq 0 ]; then
  set -- scenes/paper/meander_piers.toml scenes/paper/meander_bar_trees.toml \
    scenes/paper/straight_piers_no_branches.toml scenes/paper/straight_piers_branches.toml \
    scenes/ensemble/pier_pair.toml
fi
for s in "$@"; do
  for d in "$dir_a" "$dir_b"; do
    [ -f "$d/$s" ] || { echo "aims_in_turn.sh: $d/$s: no such scene" >&2; exit 2; }
  done
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
: > "$out/runs.txt"
run() { # side exe checkout scene
  "$2" run "$3/$4" -q -o "$out/run.h5" > "$out/run.log" 2>&1 ||
    { cat "$out/run.log" >&2; exit 1; }
  # "cells N  steps N  simulated T s  wall W s ..." (the run part)
  line=$(grep '^cells ' "$out/run.log") ||
    { echo "aims_in_turn.sh: no summary line from $2" >&2; exit 1; }
  echo "$line" | awk -v side="$1" -v scene="$(basename "$4" .toml)" '{
    for (i = 1; i < NF; i++) { if ($i == "simulated") t = $(i + 1); if ($i == "wall") w = $(i + 1) }
    printf "%s %s %.3f s run part, %.4f s per simulated s\n", scene, side, w, w / t }' |
    tee -a "$out/runs.txt"
}
for r in $(seq "$rounds"); do
  for s in "$@"; do
    if [ $((r % 2)) -eq 1 ]; then order="A B"; else order="B A"; fi
    for side in $order; do
      if [ "$side" = A ]; then run A "$a" "$dir_a" "$s"; else run B "$b" "$dir_b" "$s"; fi
    done
  done
done
awk '{ k = $1 " " $2; n[k]++; run[k] += $3; per[k] += $7
       if (!(k in min) || $7 < min[k]) min[k] = $7
       scenes[$1] = 1 }
  END { for (s in scenes) {
          a = s " A"; b = s " B"
          printf "%s, %d runs each: A %.4f (fastest %.4f), B %.4f (fastest %.4f) s per simulated s, run parts %.3f and %.3f s (means); B/A %.2f\n",
            s, n[a], per[a] / n[a], min[a], per[b] / n[b], min[b], run[a] / n[a], run[b] / n[b],
            (per[b] / n[b]) / (per[a] / n[a]) } }' "$out/runs.txt" | sort
