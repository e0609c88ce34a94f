#!/usr/bin/env bash
# `make bench` for the dem stage: particle-steps per second of settle.scene
# with 50,000 particles (a 50 x 2 mm slab of Table S2 beads, dt = 2e-6 s) on
# 1 and 2 OpenMP threads, medians of repeated runs, in two states:
#   pour    the random insertion falling onto the floor (dilute, many list builds)
#   packed  the settled bed (dense: about 6 contacts a particle)
# and the LIGGGHTS comparison slab (20,480 spheres, 20 x 2 x 30 mm, vibrated at
# 5 Hz, 8 mm), beside LIGGGHTS where it is installed (skipped otherwise).
# Usage: bench.sh VFB OUTDIR   (env: DEM_BENCH_REPS=3, DEM_BENCH_STEPS=1000)
set -u
VFB=$1; OUT=$2
REPS=${DEM_BENCH_REPS:-3}; STEPS=${DEM_BENCH_STEPS:-1000}
N=50000; W=0.05
S=models/dem/settle.scene
mkdir -p "$OUT"
T=$(awk -v s="$STEPS" 'BEGIN{printf "%.9g", s*2e-6}')
common=(--quiet --set dem.particle_snapshots=false --set output.fields=false --set run.t_end=$T)

median() { sort -g | awk '{a[NR]=$1} END{if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
rate() { sed -n 's/^particle_steps_per_s = //p' "$1/summary.txt"; }

echo "dem bench: $N particles, $STEPS steps a run, $REPS runs each (load: $(cut -d' ' -f1-3 /proc/loadavg))"
# a settled 50,000-particle bed to start the packed runs from (lattice start, 20 ms)
if [ ! -s "$OUT/packed50k.csv" ]; then
  echo "preparing a settled bed of $N particles (20 ms of settling)..."
  $VFB run --force $S --out "$OUT/prep50k" --quiet --set dem.particles=$N --set domain.width=$W --set dem.setup=lattice \
    --set run.t_end=0.02 --set dem.particle_snapshots=false --set output.fields=false || exit 1
  cp "$OUT/prep50k/particles.csv" "$OUT/packed50k.csv"
fi
if [ ! -s "$OUT/slab20k.csv" ]; then
  echo "preparing the 20,480-sphere comparison slab (20 ms of settling)..."
  $VFB run --force $S --out "$OUT/prep20k" --quiet --set dem.setup=lattice --set run.t_end=0.02 \
    --set dem.particle_snapshots=false --set output.fields=false || exit 1
  cp "$OUT/prep20k/particles.csv" "$OUT/slab20k.csv"
fi

dat="$OUT/dem-bench.dat"
echo "# case threads median_particle_steps_per_s runs..." > "$dat"
for case in pour packed slab20k-vibrated; do
  for t in 1 2; do
    rs=()
    for r in $(seq "$REPS"); do
      d="$OUT/run-$case-$t-$r"; rm -rf "$d"
      case $case in
        pour) $VFB run --force $S --out "$d" "${common[@]}" --set dem.particles=$N --set domain.width=$W --set dem.threads=$t ;;
        packed) $VFB run --force $S --out "$d" "${common[@]}" --set dem.setup=file --set dem.particle_file="$OUT/packed50k.csv" \
                  --set domain.width=$W --set dem.threads=$t ;;
        slab20k-vibrated) $VFB run --force $S --out "$d" "${common[@]}" --set dem.setup=file --set dem.particle_file="$OUT/slab20k.csv" \
                  --set vibration.frequency=5 --set vibration.amplitude=8e-3 --set dem.threads=$t ;;
      esac || exit 1
      rs+=("$(rate "$d")")
    done
    m=$(printf '%s\n' "${rs[@]}" | median)
    echo "$case $t $m ${rs[*]}" >> "$dat"
    printf '  %-18s %d thread(s): median %.3g particle-steps/s  (runs: %s)\n' "$case" "$t" "$m" "${rs[*]}"
  done
done

if command -v liggghts > /dev/null 2>&1 || command -v lmp_auto > /dev/null 2>&1; then
  L=$(command -v liggghts || command -v lmp_auto)
  echo "LIGGGHTS: $L on models/dem/liggghts-slab.in (1 core)"
  awk -F, 'NR>2{printf "%d 1 %.9g 2500 %.9g %.9g %.9g\n", NR-2, $7, $1, $2, $3}' "$OUT/slab20k.csv" > "$OUT/slab20k.data.body"
  n=$(wc -l < "$OUT/slab20k.data.body")
  { echo "LIGGGHTS data: vfb slab"; echo; echo "$n atoms"; echo "1 atom types"; echo;
    echo "0 0.02 xlo xhi"; echo "0 0.002 ylo yhi"; echo "0 0.03 zlo zhi"; echo; echo "Atoms"; echo;
    cat "$OUT/slab20k.data.body";
    # the same velocities as vfb starts from (so both rebuild their lists alike)
    echo; echo "Velocities"; echo
    awk -F, 'NR>2{printf "%d %.9g %.9g %.9g 0 0 0\n", NR-2, $4, $5, $6}' "$OUT/slab20k.csv"; } > "$OUT/slab20k.data"
  # REPS runs: particle-steps/s by the process wall time and by LIGGGHTS'
  # own loop time ("Loop time of T on 1 procs for S steps")
  lw=(); ll=()
  for r in $(seq "$REPS"); do
    t0=$(date +%s.%N)
    (cd "$OUT" && "$L" -in "$OLDPWD/models/dem/liggghts-slab.in" -var steps "$STEPS" > liggghts.log 2>&1)
    rc=$?; t1=$(date +%s.%N)
    if [ $rc -ne 0 ]; then
      echo "  LIGGGHTS failed (see $OUT/liggghts.log); E = 1e6 Pa needs a build with soft_particles"
      break
    fi
    lw+=("$(awk -v n="$n" -v s="$STEPS" -v a="$t0" -v b="$t1" 'BEGIN{printf "%.4g", n*s/(b-a)}')")
    ll+=("$(awk -v n="$n" '/^Loop time of/ {printf "%.4g", n*$9/$4}' "$OUT/liggghts.log")")
  done
  if [ ${#lw[@]} -gt 0 ]; then
    mw=$(printf '%s\n' "${lw[@]}" | median); ml=$(printf '%s\n' "${ll[@]}" | median)
    echo "liggghts 1 $mw ${lw[*]}" >> "$dat"
    echo "liggghts-loop 1 $ml ${ll[*]}" >> "$dat"
    ours=$(awk '$1=="slab20k-vibrated" && $2==1 {print $3}' "$dat")
    ours2=$(awk '$1=="slab20k-vibrated" && $2==2 {print $3}' "$dat")
    echo "  LIGGGHTS 1 core: median $mw particle-steps/s by process wall (runs: ${lw[*]}), $ml by its loop time (runs: ${ll[*]})"
    echo "  vfb/LIGGGHTS, 1 thread: $(awk -v a="$ours" -v b="$mw" -v c="$ml" 'BEGIN{printf "%.3g (wall), %.3g (loop)", a/b, a/c}');" \
      "2 threads against 1 LIGGGHTS core: $(awk -v a="$ours2" -v b="$mw" -v c="$ml" 'BEGIN{printf "%.3g (wall), %.3g (loop)", a/b, a/c}')"
  fi
else
  echo "  LIGGGHTS not installed: comparison skipped (the issue quotes ~6e6 particle-steps/s on one core)"
fi
echo "wrote $dat"
