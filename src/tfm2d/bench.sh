#!/usr/bin/env bash
# Benchmarks of the tfm2d stage (make bench): medians of 3 runs.
#  1. cell-updates per second on the 1 mm Table S4 grid (figS5-proposed,
#     200 x 160 cells, the first 0.03 s), on 1 and on 2 threads;
#  2. the 4 mm classroom scene (figS5-proposed, 50 x 40 cells) for 10 s, on 1
#     and on 2 threads;
#  3. the full figS5-proposed scene (1 mm, 10 s, fields every 0.02 s as the
#     scene writes them) on 2 threads, TFM2D_BENCH_FULL times (default 3: the
#     median of 3; about 9 min each on this machine when idle, more when loaded);
#     TFM2D_BENCH_FULL=0 skips it.
# VFB is build-pgo/vfb under make bench (the profile-guided build: the same
# numbers as build/vfb; TFM2D_VFB=build/vfb to time the release build).
# Writes BENCH_DIR/tfm2d.txt. OpenMP waits as its default (spin, then sleep):
# right on an otherwise idle machine; on a loaded one set
# OMP_WAIT_POLICY=PASSIVE or use one thread (spinning threads that lose their
# core cost up to 10x, measured; src/tfm2d/README.md).
set -u
VFB=$1; OUT=$2
nfull=${TFM2D_BENCH_FULL:-3}
case $nfull in
  '' | *[!0-9]*)
    echo "bench: TFM2D_BENCH_FULL = '$nfull'; allowed: a count of full 1 mm runs (0 skips them)" >&2
    exit 2 ;;
esac
mkdir -p "$OUT"
res="$OUT/tfm2d.txt"
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
key() { sed -n "s/^$2 = //p" "$1/summary.txt"; }
# run_case NAME THREADS KEY [--set ...]: 3 runs of figS5-proposed with the
# given settings; prints one line per run (4 mm) and the median of KEY
run_case() {
  local name=$1 th=$2 k=$3
  shift 3
  local vals=() d
  for r in 1 2 3; do
    d="$OUT/tfm2d-$name-t$th-$r"
    rm -rf "$d"
    OMP_NUM_THREADS=$th "$VFB" run --force models/tfm2d/figS5-proposed.scene "$@" --set output.fields=false \
      --out "$d" --quiet >/dev/null 2>&1
    vals+=("$(key "$d" "$k")")
    [ "$name" = 4mm ] && echo "# 4 mm run $r, $th thread(s): status $(key "$d" status), wall $(key "$d" wall_s) s, $(key "$d" steps) steps, $(key "$d" cell_updates_per_s) cell-updates/s"
  done
  printf '%s\n' "${vals[@]}" | median
  echo "${vals[*]}" >"$OUT/.runs"
}
{
  echo "# tfm2d benchmarks ($(date -u +%F), $(nproc) cores, OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-default}, load $(cut -d' ' -f1 /proc/loadavg), program $VFB)"
  for th in 1 2; do
    m=$(run_case 1mm $th cell_updates_per_s --set run.t_end=0.03)
    echo "1mm_cell_updates_per_s_median_threads$th = $m   # runs: $(cat "$OUT/.runs")"
  done
  for th in 1 2; do
    out=$(run_case 4mm $th wall_s --set grid.dx=0.004)
    echo "$out" | sed '$d'
    echo "4mm_10s_wall_s_median_threads$th = $(echo "$out" | tail -n 1)   # target <= 30 s; runs: $(cat "$OUT/.runs")"
  done
  if [ "$nfull" -gt 0 ]; then
    walls=()
    for r in $(seq 1 "$nfull"); do
      d="$OUT/tfm2d-1mm-full-$r"
      rm -rf "$d"
      echo "bench: full 1 mm scene, run $r of $nfull ($(date -u +%T) UTC)" >&2
      OMP_NUM_THREADS=2 "$VFB" run --force models/tfm2d/figS5-proposed.scene --out "$d" --quiet >/dev/null 2>&1
      echo "# 1 mm 10 s run $r, 2 threads: status $(key "$d" status), wall $(key "$d" wall_s) s, $(key "$d" steps) steps + $(key "$d" rejected_steps) retries, max_eps_s $(key "$d" max_eps_s), dp_over_weight $(key "$d" dp_over_weight)"
      walls+=("$(key "$d" wall_s)")
    done
    echo "1mm_10s_wall_s_median = $(printf '%s\n' "${walls[@]}" | median)   # target <= 600 s; runs: ${walls[*]}"
  fi
} | tee "$res"
