#!/usr/bin/env bash
# Benchmarks of the tfm2d stage (make bench): medians of 3 runs.
#  1. cell-updates per second on the 1 mm Table S4 grid (figS5-proposed,
#     200 x 160 cells, the first 0.05 s);
#  2. the 4 mm classroom scene (figS5-proposed, 50 x 40 cells) for 10 s.
# Writes BENCH_DIR/tfm2d.txt.
set -u
VFB=$1; OUT=$2
# OpenMP threads that wait passively: on a loaded 2-core machine spinning
# threads cost up to 7x (measured); see src/tfm2d/README.md
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
mkdir -p "$OUT"
res="$OUT/tfm2d.txt"
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
key() { sed -n "s/^$2 = //p" "$1/summary.txt"; }
{
  echo "# tfm2d benchmarks ($(date -u +%F), $(nproc) cores, OMP_WAIT_POLICY=$OMP_WAIT_POLICY, load $(cut -d' ' -f1 /proc/loadavg))"
  for th in 1 2; do
    rates=()
    for r in 1 2 3; do
      d="$OUT/tfm2d-1mm-t$th-$r"
      OMP_NUM_THREADS=$th "$VFB" run models/tfm2d/figS5-proposed.scene --set run.t_end=0.02 \
        --set output.fields=false --out "$d" --quiet >/dev/null 2>&1
      rates+=("$(key "$d" cell_updates_per_s)")
    done
    echo "1mm_cell_updates_per_s_median_threads$th = $(printf '%s\n' "${rates[@]}" | median)   # runs: ${rates[*]}"
  done
  walls=()
  for r in 1 2 3; do
    d="$OUT/tfm2d-4mm-$r"
    "$VFB" run models/tfm2d/figS5-proposed.scene --set grid.dx=0.004 --set output.fields=false \
      --out "$d" --quiet >/dev/null 2>&1
    walls+=("$(key "$d" wall_s)")
    echo "# 4 mm run $r: status $(key "$d" status), wall $(key "$d" wall_s) s, $(key "$d" cell_updates_per_s) cell-updates/s"
  done
  echo "4mm_10s_wall_s_median = $(printf '%s\n' "${walls[@]}" | median)   # target <= 30 s; runs: ${walls[*]}"
} | tee "$res"
