#!/usr/bin/env bash
# Command-line tests of the dem stage: the collision scene, a small settled
# slab (the weight balance), bad scenes (exit 2, one clear message, nothing
# written), particle files in and out, snapshots that vfb analyze reads.
source "$(dirname "$0")/lib.sh"
S=models/dem

# -- collision.scene: restitution within 0.005 of e, Hertz duration within 5 %
for e in 0.97 0.5; do
  expect_exit 0 "collision e=$e runs" $VFB run $S/collision.scene --out "$TMP/col$e" --set material.restitution=$e
  em=$(summary_value "$TMP/col$e/summary.txt" restitution_measured)
  if awk -v a="$em" -v b="$e" 'BEGIN{exit !(a-b<=0.005 && b-a<=0.005)}'; then ok "restitution $em vs $e"; else bad "restitution e=$e" "measured $em"; fi
done
tc=$(summary_value "$TMP/col0.97/summary.txt" contact_time_s)
th=$(summary_value "$TMP/col0.97/summary.txt" contact_time_hertz_s)
if awk -v a="$tc" -v b="$th" 'BEGIN{r=a/b; exit !(r>0.95 && r<1.05)}'; then ok "contact time $tc vs Hertz $th"; else bad "contact time" "$tc vs Hertz $th"; fi
for k in impact_speed restitution_measured contact_time_s particles steps wall_s particle_steps_per_s; do
  v=$(summary_value "$TMP/col0.97/summary.txt" $k)
  if [ -n "$v" ]; then ok "collision summary has $k"; else bad "collision summary" "no $k"; fi
done

# -- a small settled slab: bottom + walls carry the weight within 1 %
expect_exit 0 "settle small slab" $VFB run $S/settle.scene --out "$TMP/settle" \
  --set dem.particles=600 --set domain.width=0.0025 --set run.t_end=0.08 --set dem.average_window=0.02 \
  --set output.interval=0.04 --set dem.threads=1 --set output.format=vtk-legacy
sum="$TMP/settle/summary.txt"
sw=$(summary_value "$sum" support_over_weight); ws=$(summary_value "$sum" wall_share); es=$(summary_value "$sum" eps_s_bulk)
if awk -v a="$sw" 'BEGIN{exit !(a>0.99 && a<1.01)}'; then ok "support/weight = $sw (wall share $ws)"; else bad "support/weight" "$sw"; fi
# random packings of frictional spheres beside flat walls: 0.55 .. 0.64
if awk -v a="$es" 'BEGIN{exit !(a>0.55 && a<0.64)}'; then ok "settled eps_s = $es"; else bad "settled eps_s" "$es"; fi
for k in particles steps wall_s particle_steps_per_s wall_share; do
  v=$(summary_value "$sum" $k); if [ -n "$v" ]; then ok "settle summary has $k"; else bad "settle summary" "no $k"; fi
done
# snapshots: particle polydata with the three point fields; eps_s fields that vfb analyze reads
f=$(ls "$TMP/settle/particles/"*.vtk | tail -1)
if grep -q "DATASET POLYDATA" "$f" && grep -q "VECTORS velocity" "$f" && grep -q "SCALARS radius" "$f" \
   && grep -q "SCALARS force_over_weight" "$f"; then ok "particle VTK polydata"; else bad "particle VTK" "$f"; fi
if [ -s "$TMP/settle/fields/index.txt" ] && grep -q "SCALARS eps_s" "$TMP/settle/fields/00000.vtk"; then ok "eps_s fields"; else bad "eps_s fields" "missing"; fi
expect_exit 0 "vfb analyze reads a dem run" $VFB analyze "$TMP/settle" --frequency 5

# -- the saved packing reads back
expect_exit 0 "setup = file from particles.csv" $VFB run $S/settle.scene --out "$TMP/reread" \
  --set dem.setup=file --set dem.particle_file="$TMP/settle/particles.csv" --set domain.width=0.0025 --set run.t_end=2e-3
n=$(summary_value "$TMP/reread/summary.txt" particles)
[ "$n" = 600 ] && ok "600 particles read back" || bad "read back" "$n particles"

# -- OpenMP: each particle's forces are summed in the same order on any
# number of threads, so 1 and 2 threads give the same bits
for t in 1 2; do
  expect_exit 0 "short run on $t threads" $VFB run $S/settle.scene --out "$TMP/thr$t" --set dem.threads=$t \
    --set dem.setup=file --set dem.particle_file="$TMP/settle/particles.csv" --set domain.width=0.0025 --set run.t_end=1e-3
done
cmp -s "$TMP/thr1/particles.csv" "$TMP/thr2/particles.csv" && ok "1 and 2 threads: identical particles" || bad "threads" "1 and 2 threads differ"
# the same with enough beads for several force chunks (4,200: 2 chunks, the
# loops in parallel, cross-chunk slots in use), 1 ms from a lattice
for t in 1 2; do
  expect_exit 0 "4,200 beads on $t threads" $VFB run $S/settle.scene --out "$TMP/chunk$t" --set dem.threads=$t \
    --set dem.setup=lattice --set dem.particles=4200 --set domain.width=0.01 --set run.t_end=1e-3 \
    --set dem.particle_snapshots=false --set output.fields=false --quiet
done
grep -q "2 force chunks" "$TMP/chunk1/log.txt" && ok "4,200 beads: 2 force chunks" || bad "chunks" "$(grep 'force chunks' "$TMP/chunk1/log.txt")"
cmp -s "$TMP/chunk1/particles.csv" "$TMP/chunk2/particles.csv" && ok "4,200 beads, 1 and 2 threads: identical particles" \
  || bad "threads (chunks)" "1 and 2 threads differ"

# -- checkpoint and restart: a run split in two (the break between gas and
# list steps, at t = 10.23 ms) equals the unsplit run bit for bit
rs="--quiet --set dem.particles=600 --set domain.width=0.0025 --set dem.threads=1 --set output.interval=0.004"
# shellcheck disable=SC2086
expect_exit 0 "unsplit run to 20 ms" $VFB run $S/settle.scene --out "$TMP/rsA" $rs --set run.t_end=0.02
# shellcheck disable=SC2086
expect_exit 0 "first half to 10.23 ms" $VFB run $S/settle.scene --out "$TMP/rsB" $rs --set run.t_end=0.01023
[ -s "$TMP/rsB/checkpoint.bin" ] && ok "checkpoint.bin written at the end" || bad "checkpoint" "no checkpoint.bin"
# shellcheck disable=SC2086
expect_exit 0 "restart to 20 ms" $VFB run $S/settle.scene --restart "$TMP/rsB" $rs --set run.t_end=0.02
grep -q "restarted from .* at t = 0.01023 s (step 5115)" "$TMP/rsB/log.txt" && ok "log names the restart" || bad "restart log" "no restart line"
cmp -s "$TMP/rsA/particles.csv" "$TMP/rsB/particles.csv" && ok "split run == unsplit run: particles bit for bit" \
  || bad "restart" "particles differ"
cmp -s "$TMP/rsA/series.dat" "$TMP/rsB/series.dat" && ok "split run == unsplit run: series.dat" || bad "restart" "series.dat differs"
cmp -s "$TMP/rsA/particles/index.txt" "$TMP/rsB/particles/index.txt" && ok "snapshot index continues" || bad "restart" "snapshot index differs"
for k in support_over_weight eps_s_bulk_mean force_over_weight_max_mean; do
  a=$(summary_value "$TMP/rsA/summary.txt" $k); b=$(summary_value "$TMP/rsB/summary.txt" $k)
  [ -n "$a" ] && [ "$a" = "$b" ] && ok "restart: $k identical ($a)" || bad "restart $k" "$a vs $b"
done
expect_exit 2 "restart from a folder without a checkpoint" $VFB run $S/settle.scene --restart "$TMP/nock" --quiet

# -- classroom 2D mode (dem.plane): 300 beads poured in one layer stay in
# the plane to the bit (nothing pushes them out), the side walls carry
# nothing, and the floor carries the weight (2 %: 100 ms, still settling)
expect_exit 0 "plane (2D) pour" $VFB run $S/settle.scene --out "$TMP/plane" --quiet --set dem.plane=true \
  --set dem.particles=300 --set domain.width=0.005 --set run.t_end=0.1 --set dem.threads=1 --set dem.average_window=0.01
awk -F, 'BEGIN{m=0} NR>2{dy=$2-0.001; if (dy<0) dy=-dy; v=$5; if (v<0) v=-v; if (dy+v>m) m=dy+v} END{exit !(m == 0)}' \
  "$TMP/plane/particles.csv" && ok "plane: y = depth/2 and v_y = 0 exactly" || bad "plane" "beads left the plane"
ws=$(summary_value "$TMP/plane/summary.txt" wall_share); so=$(summary_value "$TMP/plane/summary.txt" support_over_weight)
[ "$ws" = 0 ] && ok "plane: side walls carry nothing" || bad "plane walls" "$ws"
awk -v a="$so" 'BEGIN{exit !(a > 0.98 && a < 1.02)}' && ok "plane: floor carries the weight ($so)" || bad "plane support" "$so"
expect_exit 2 "plane with gas" $VFB run $S/settle.scene --out "$TMP/bad0" --set dem.plane=true --set dem.gas=column
expect_stderr "dem.plane|2D \\(plane\\) mode .* allowed: dem.gas = none" "plane-gas message"

# -- bad scenes: exit 2, one line naming FILE:LINE, nothing written
expect_exit 2 "dt too large vs Rayleigh" $VFB run $S/settle.scene --out "$TMP/bad1" --set dem.dt=1e-5
expect_stderr "--set:1: dt = 1e-05 s is .* Rayleigh time .* allowed: dt <=" "dt message"
expect_err_lines 1 "dt: one line"
[ ! -e "$TMP/bad1" ] && ok "dt: nothing written" || bad "dt" "run folder written"

printf 'x,y,z,vx,vy,vz,d\n0.001,0.001,0.0005,0,0,0,238e-6\n0.00115,0.001,0.0005,0,0,0,238e-6\n' > "$TMP/overlap.csv"
expect_exit 2 "overlapping particles" $VFB run $S/settle.scene --out "$TMP/bad2" --set dem.setup=file --set dem.particle_file="$TMP/overlap.csv"
expect_stderr "overlap.csv:3: particles 0 and 1 overlap by .* allowed: at most 5 %" "overlap message"
[ ! -e "$TMP/bad2" ] && ok "overlap: nothing written" || bad "overlap" "run folder written"

printf 'x,y,z,vx,vy,vz,d\n0.001,0.001,0.0005,0,0,0,238e-6\n0.002,0.0025,0.0005,0,0,0,238e-6\n' > "$TMP/outside.csv"
expect_exit 2 "particle outside the box" $VFB run $S/settle.scene --out "$TMP/bad3" --set dem.setup=file --set dem.particle_file="$TMP/outside.csv"
expect_stderr "outside.csv:3: particle 1 .* outside the box" "outside message"

printf 'x,y,z,vx,vy,vz\n0.001,0.001,0.0005,0,0,0\n' > "$TMP/header.csv"
expect_exit 2 "bad CSV header" $VFB run $S/settle.scene --out "$TMP/bad4" --set dem.setup=file --set dem.particle_file="$TMP/header.csv"
expect_stderr "header.csv:1: the header" "header message"

expect_exit 2 "box too thin" $VFB run $S/settle.scene --out "$TMP/bad5" --set domain.depth=2e-4
expect_stderr "domain.depth|depth" "thin box message"
finish
