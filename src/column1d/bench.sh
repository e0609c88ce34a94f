#!/usr/bin/env bash
# Benchmark of the column1d stage (make bench): two vibration cycles (0.4 s)
# of models/column1d/vibrated-proposed.scene at N = 200 cells, rtol 1e-6,
# 5 runs; prints and writes the median wall time of the whole run (U_mf
# measured by the auto procedure included) and of the CVODE integration
# alone. The issue's limit: 2 s wall on the 2-core CI machine.
#   bash src/column1d/bench.sh build/vfb build/bench
set -u
VFB=${1:-build/vfb}
OUT=${2:-build/bench}
mkdir -p "$OUT"
walls=(); ints=()
for i in 1 2 3 4 5; do
  d="$OUT/column1d-run$i"
  "$VFB" run --force models/column1d/vibrated-proposed.scene --set column1d.cells=200 \
    --set column1d.rtol=1e-6 --set run.t_end=0.4 --set column1d.figures=false \
    --out "$d" --quiet || { echo "column1d bench: run $i failed"; exit 1; }
  walls+=("$(sed -n 's/^wall_s = //p' "$d/summary.txt")")
  ints+=("$(sed -n 's/^integration_wall_s = //p' "$d/summary.txt")")
done
median() { printf '%s\n' "$@" | sort -g | sed -n 3p; }
mw=$(median "${walls[@]}"); mi=$(median "${ints[@]}")
steps=$(sed -n 's/^cvode_steps = //p' "$OUT/column1d-run1/summary.txt")
verdict=$(awk -v w="$mw" 'BEGIN { print (w <= 2.0) ? "within" : "OVER" }')
{
  echo "# column1d bench: vibrated-proposed, 2 cycles (0.4 s), N = 200, rtol 1e-6, 5 runs"
  echo "wall_s_median = $mw"
  echo "integration_wall_s_median = $mi"
  echo "wall_s_all = ${walls[*]}"
  echo "cvode_steps = $steps"
  echo "limit_s = 2 ($verdict)"
} | tee "$OUT/column1d.txt"
