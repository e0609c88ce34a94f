#!/usr/bin/env bash
# vfb's DEM scenes on LIGGGHTS: `vfb export liggghts` refuses what LIGGGHTS
# cannot express (always tested); where LIGGGHTS is installed (Debian package
# liggghts, `scripts/install-deps --bench`; skipped with a message otherwise)
# the collision and the small settle scene run in both engines from the same
# particles for the same steps, `vfb import liggghts` reads the LIGGGHTS run
# back, and the two agree within stated tolerances:
#   collision: restitution within 1e-3, contact time within 1 % (and each
#     within 5 % of Hertz);
#   settle (600 beads, 2.5 x 2 mm, 0.08 s, unvibrated): support / weight
#     within 1 % of 1 in each; bed height within 0.5 d_p; bulk eps_s within
#     0.02; mean contact force over weight within 10 %;
# and vfb dem-figure and vfb analyze read the imported run.
source "$(dirname "$0")/lib.sh"
S=models/dem

# -- refusals (no LIGGGHTS needed): exit 2, the reason, nothing written
expect_exit 2 "export refuses the coupled gas" "$VFB" export liggghts $S/figS3.scene --out "$TMP/no1"
expect_stderr "dem.gas = coupled.*CFDEMcoupling.*--dry" "the reason names CFDEMcoupling and --dry"
[ ! -e "$TMP/no1" ] && ok "nothing written" || bad "nothing written" "$(ls "$TMP/no1")"
expect_exit 2 "export refuses protocol = umf" "$VFB" export liggghts $S/umf.scene --out "$TMP/no2"
expect_stderr "protocol = umf" "the reason names the protocol"
expect_exit 2 "export refuses the 2D mode" "$VFB" export liggghts $S/settle.scene --set dem.plane=true --out "$TMP/no3"
expect_stderr "dem.plane.*discs" "the reason names the 2D mode"
expect_exit 2 "export refuses a tfm2d scene" "$VFB" export liggghts models/tfm2d/settled.scene --out "$TMP/no4"
expect_exit 2 "a bad --set is refused" "$VFB" export liggghts $S/settle.scene --set dem.dt=-1 --out "$TMP/no5"
expect_exit 2 "import of a folder that is not an export" "$VFB" import liggghts "$TMP"
expect_exit 0 "export collision (not run)" "$VFB" export liggghts $S/collision.scene --out "$TMP/nd"
expect_exit 2 "import of an export that LIGGGHTS did not run" "$VFB" import liggghts "$TMP/nd"
expect_stderr "no particles.*dump files" "the reason: no dumps"
# --dry: the gas scene without its gas, said in the input and on stdout
expect_exit 0 "export --dry of the coupled Fig. S3 scene" "$VFB" export liggghts $S/figS3.scene --dry --out "$TMP/dry"
grep -q "^# --dry: the scene's gas (dem.gas = coupled) is left out" "$TMP/dry/in.vfb" && expect_stdout "the gas is left out" "--dry says so" \
  || bad "--dry says so" "$(head -5 "$TMP/dry/in.vfb")"
n=$(sed -n 's/^\([0-9]*\) atoms$/\1/p' "$TMP/dry/data.vfb")
[ "$n" = 10000 ] && ok "data file: 10000 particles" || bad "data file" "$n atoms"
grep -Fq "variable        g equal 9.81+(2*PI*5)^2*0.0080000000000000002*sin(2*PI*5*time)" "$TMP/dry/in.vfb" \
  && ok "the vibration as oscillating gravity" || bad "vibration" "$(grep 'variable        g' "$TMP/dry/in.vfb")"

L=$(command -v liggghts || true)
if [ -z "$L" ]; then
  echo "skip - LIGGGHTS is not installed (scripts/install-deps --bench installs it): the two-engine comparison did not run"
  finish; exit $?
fi

# -- the collision in both engines
expect_exit 0 "export collision" "$VFB" export liggghts $S/collision.scene --out "$TMP/lc"
(cd "$TMP/lc" && "$L" -in in.vfb > run.out 2>&1) && ok "LIGGGHTS runs the collision" || bad "LIGGGHTS collision" "$(tail -3 "$TMP/lc/run.out")"
expect_exit 0 "import the collision" "$VFB" import liggghts "$TMP/lc"
expect_exit 0 "vfb runs the collision" "$VFB" run $S/collision.scene --out "$TMP/vc" --quiet
eL=$(summary_value "$TMP/lc/summary.txt" restitution_measured); eV=$(summary_value "$TMP/vc/summary.txt" restitution_measured)
tL=$(summary_value "$TMP/lc/summary.txt" contact_time_s); tV=$(summary_value "$TMP/vc/summary.txt" contact_time_s)
tH=$(summary_value "$TMP/vc/summary.txt" contact_time_hertz_s)
awk -v a="$eL" -v b="$eV" 'BEGIN { exit !(a - b < 1e-3 && b - a < 1e-3 && a > 0.96 && a < 0.98) }' \
  && ok "restitution: LIGGGHTS $eL, vfb $eV" || bad "restitution" "LIGGGHTS $eL, vfb $eV"
awk -v a="$tL" -v b="$tV" -v h="$tH" 'BEGIN { exit !(a / b > 0.99 && a / b < 1.01 && a / h > 0.95 && a / h < 1.05) }' \
  && ok "contact time: LIGGGHTS $tL s, vfb $tV s (Hertz $tH s)" || bad "contact time" "LIGGGHTS $tL, vfb $tV, Hertz $tH"

# -- the settle scene, small, in both engines
SET=(--set dem.particles=600 --set domain.width=0.0025 --set run.t_end=0.08 --set dem.average_window=0.02
  --set output.interval=0.04 --set dem.threads=1)
expect_exit 0 "export settle (600 beads)" "$VFB" export liggghts $S/settle.scene "${SET[@]}" --out "$TMP/ls"
(cd "$TMP/ls" && "$L" -in in.vfb > run.out 2>&1) && ok "LIGGGHTS runs the settle scene" || bad "LIGGGHTS settle" "$(tail -3 "$TMP/ls/run.out")"
expect_exit 0 "import the settle run" "$VFB" import liggghts "$TMP/ls"
expect_exit 0 "vfb runs the settle scene" "$VFB" run $S/settle.scene "${SET[@]}" --out "$TMP/vs" --quiet
# the same particles at the start: the t = 0 snapshots of both hold the same points to the bit
if command -v python3 > /dev/null; then
  python3 tests/vtk_xml.py same-points "$TMP/ls/particles/00000.vtp" "$TMP/vs/particles/00000.vtp" > "$TMP/py.out" 2>&1 \
    && ok "both engines start from the same 600 particles" || bad "the same start" "$(cat "$TMP/py.out")"
fi
sL=$(summary_value "$TMP/ls/summary.txt" support_over_weight); sV=$(summary_value "$TMP/vs/summary.txt" support_over_weight)
hL=$(summary_value "$TMP/ls/summary.txt" bed_height_m); hV=$(summary_value "$TMP/vs/summary.txt" bed_height_m)
bL=$(summary_value "$TMP/ls/summary.txt" eps_s_bulk); bV=$(summary_value "$TMP/vs/summary.txt" eps_s_bulk)
fL=$(summary_value "$TMP/ls/summary.txt" force_over_weight_mean); fV=$(summary_value "$TMP/vs/summary.txt" force_over_weight_mean)
awk -v a="$sL" -v b="$sV" 'BEGIN { exit !(a > 0.99 && a < 1.01 && b > 0.99 && b < 1.01) }' \
  && ok "support / weight: LIGGGHTS $sL, vfb $sV" || bad "support / weight" "LIGGGHTS $sL, vfb $sV"
awk -v a="$hL" -v b="$hV" 'BEGIN { d = a - b; exit !(d < 0.5 * 238e-6 && -d < 0.5 * 238e-6) }' \
  && ok "bed height: LIGGGHTS $hL m, vfb $hV m" || bad "bed height" "LIGGGHTS $hL, vfb $hV"
awk -v a="$bL" -v b="$bV" 'BEGIN { exit !(a - b < 0.02 && b - a < 0.02) }' \
  && ok "bulk eps_s: LIGGGHTS $bL, vfb $bV" || bad "bulk eps_s" "LIGGGHTS $bL, vfb $bV"
awk -v a="$fL" -v b="$fV" 'BEGIN { exit !(a / b > 0.9 && a / b < 1.1) }' \
  && ok "mean contact force / weight: LIGGGHTS $fL, vfb $fV" || bad "force / weight" "LIGGGHTS $fL, vfb $fV"
# the imported run as a vfb run folder
[ -f "$TMP/ls/particles/00002.vtp" ] && [ -f "$TMP/ls/particles/particles.pvd" ] && [ -f "$TMP/ls/fields/00002.vti" ] \
  && ok "imported snapshots: particles .vtp, eps_s .vti" || bad "imported snapshots" "$(ls "$TMP/ls/particles")"
[ "$(awk -F, 'NR > 2' "$TMP/ls/particles.csv" | wc -l)" -eq 600 ] && ok "imported particles.csv: 600" || bad "particles.csv" "count"
expect_exit 0 "vfb dem-figure reads the LIGGGHTS run" "$VFB" dem-figure "$TMP/ls" --from 0
expect_exit 0 "vfb analyze reads the LIGGGHTS run" "$VFB" analyze "$TMP/ls" --frequency 5
finish
