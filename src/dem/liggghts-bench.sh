#!/usr/bin/env bash
# `make bench` for vfb's DEM against LIGGGHTS through `vfb export liggghts`:
# the 20,480-bead comparison slab (settle.scene, 20 x 2 x 30 mm, Table S2
# beads) settled by vfb, then vibrated (5 Hz, 8 mm) for STEPS steps from the
# same particles in both engines, runs alternating, REPS runs each; medians
# of particle-steps per second per core: vfb on 1 and 2 OpenMP threads,
# LIGGGHTS on 1 and 2 MPI processes (by its loop time). Skipped (exit 0)
# where LIGGGHTS is not installed.
# Usage: liggghts-bench.sh VFB OUTDIR   (env: DEM_BENCH_REPS=3, DEM_BENCH_STEPS=1000)
set -u
VFB=$1; OUT=$2
REPS=${DEM_BENCH_REPS:-3}; STEPS=${DEM_BENCH_STEPS:-1000}
L=$(command -v liggghts || true)
if [ -z "$L" ]; then
  echo "liggghts bench: LIGGGHTS is not installed (scripts/install-deps --bench): skipped"
  exit 0
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
S=models/dem/settle.scene
mkdir -p "$OUT"
median() { sort -g | awk '{a[NR]=$1} END{if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
val() { sed -n "s/^$2 = //p" "$1/summary.txt"; }
if [ ! -s "$OUT/slab20k.csv" ]; then
  echo "preparing the 20,480-bead slab (vfb, 20 ms of settling from a lattice)..."
  $VFB run $S --out "$OUT/prep20k" --quiet --set dem.setup=lattice --set run.t_end=0.02 \
    --set dem.particle_snapshots=false --set output.fields=false || exit 1
  cp "$OUT/prep20k/particles.csv" "$OUT/slab20k.csv"
fi
T=$(awk -v s="$STEPS" 'BEGIN{printf "%.9g", s*2e-6}')
PF=$(realpath "$OUT/slab20k.csv")
SET=(--set dem.setup=file --set dem.particle_file="$PF" --set vibration.frequency=5
  --set vibration.amplitude=8e-3 --set run.t_end="$T" --set output.interval="$T" --set output.fields=false)
rm -rf "$OUT/export"
$VFB export liggghts $S "${SET[@]}" --out "$OUT/export" > /dev/null || exit 1
echo "liggghts bench: 20,480 beads, $STEPS steps, $REPS runs each (load: $(cut -d' ' -f1-3 /proc/loadavg))"
declare -A rates
for r in $(seq "$REPS"); do
  for c in 1 2; do
    d="$OUT/vfb-$c-$r"; rm -rf "$d"
    $VFB run $S "${SET[@]}" --set dem.threads=$c --set dem.particle_snapshots=false --out "$d" --quiet || exit 1
    rates[vfb-$c]+="$(awk -v a="$(val "$d" particle_steps_per_s)" -v c=$c 'BEGIN{print a/c}') "
    d="$OUT/lig-$c-$r"; rm -rf "$d"; cp -r "$OUT/export" "$d"
    if [ $c = 1 ]; then (cd "$d" && "$L" -in in.vfb > run.out 2>&1)
    else (cd "$d" && mpirun -np $c --oversubscribe "$L" -in in.vfb > run.out 2>&1); fi || {
      echo "LIGGGHTS failed: $d/run.out"; exit 1; }
    "$VFB" import liggghts "$d" > /dev/null || exit 1
    rates[lig-$c]+="$(val "$d" particle_steps_per_s_per_core) "
  done
done
dat="$OUT/liggghts-bench.dat"
echo "# engine cores median_particle_steps_per_s_per_core runs..." > "$dat"
for k in vfb-1 lig-1 vfb-2 lig-2; do
  m=$(printf '%s\n' ${rates[$k]} | median)
  echo "${k%-*} ${k#*-} $m ${rates[$k]}" >> "$dat"
  printf '  %-9s %d core(s): median %.3g particle-steps/s per core  (runs: %s)\n' \
    "$([ "${k%-*}" = vfb ] && echo vfb || echo LIGGGHTS)" "${k#*-}" "$m" "${rates[$k]}"
done
echo "wrote $dat (load at the end: $(cut -d' ' -f1-3 /proc/loadavg))"
