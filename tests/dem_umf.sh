#!/usr/bin/env bash
# U_mf of a DEM bed by decreasing U (dem.protocol = umf, coupled gas): a
# small form of models/dem/umf.scene (1,200 beads, 2.5 x 2 mm, a bed some 14
# beads deep, 10 steps of 15 ms, ~10 s on one core). Checks: a table of 10
# steps; the fluidized plateau carries the bed (dp/W = 1 within 15 %); the
# fixed-bed steps rise with U and the slowest one matches Ergun at the bed's
# measured packing within 40 % (measured 1.05-1.14 over seeds 1-3; with 600
# beads, 7 deep, the bed was still compacting at the slowest step and one
# realization gave 1.23-1.56 by seed and by the last bits of the gas solve);
# the knee U_mf lies within 0.5 .. 1.5 x Ergun's at that packing (Wen-Yu,
# packing-blind, is printed beside it); bad scenes exit 2.
source "$(dirname "$0")/lib.sh"
S=models/dem
expect_exit 0 "U_mf protocol, tiny slab" $VFB run $S/umf.scene --out "$TMP/umf" --quiet --set dem.threads=1 \
  --set dem.particles=1200 --set domain.width=0.0025 --set run.t_end=0.15
t="$TMP/umf/umf.dat"; sum="$TMP/umf/summary.txt"
n=$(grep -vc '^#' "$t")
[ "$n" = 10 ] && ok "umf.dat: 10 steps" || bad "umf.dat" "$n rows"
p=$(summary_value "$sum" dp_plateau_over_weight)
awk -v p="$p" 'BEGIN{exit !(p > 0.85 && p < 1.15)}' && ok "plateau dp/W = $p (the gas carries the bed)" || bad "plateau" "$p"
# fixed-bed branch: the three slowest steps rise with U
if awk '!/^#/{u[NR]=$1; r[NR]=$4; n=NR} END{exit !(r[n] < r[n-1] && r[n-1] < r[n-2] && r[n] > 0)}' "$t"; then
  ok "fixed bed: dp/W rises with U"; else bad "fixed bed" "not monotone"; fi
# Ergun dp/W of a fixed bed at the measured eps_s (independent of the height):
# (150 mu U eps_s / (eps_g^3 d^2) + 1.75 rho_g U^2 / (eps_g^3 d)) / (rho_p g)
ratio=$(awk '!/^#/{u=$1; r=$4; e=$6} END{eg=1-e; er=(150*1.8e-5*u*e/(eg^3*238e-6^2) + 1.75*1.2*u*u/(eg^3*238e-6))/(2500*9.81); printf "%.4f", r/er}' "$t")
awk -v a="$ratio" 'BEGIN{exit !(a > 1/1.4 && a < 1.4)}' && ok "slowest step: dp / Ergun at the measured packing = $ratio" || bad "Ergun" "$ratio"
u=$(summary_value "$sum" u_mf); ue=$(summary_value "$sum" u_mf_ergun_at_packing); uw=$(summary_value "$sum" u_mf_wen_yu)
awk -v u="$u" -v e="$ue" 'BEGIN{exit !(u > 0.5 * e && u < 1.5 * e)}' && ok "U_mf = $u m/s (Ergun at the packing $ue, Wen-Yu $uw)" || bad "U_mf" "$u vs Ergun $ue"
[ -s "$TMP/umf/umf.gp" ] && ok "umf.gp written" || bad "umf.gp" "missing"
if command -v gnuplot > /dev/null; then [ -s "$TMP/umf/umf.png" ] && ok "umf.png drawn" || bad "umf.png" "missing"; fi
expect_exit 2 "protocol = umf without gas" $VFB run $S/umf.scene --out "$TMP/bad1" --set dem.gas=none
expect_stderr "umf.scene:[0-9]+: protocol = umf .* allowed: dem.gas = coupled or column" "no-gas message"
[ ! -e "$TMP/bad1" ] && ok "nothing written" || bad "bad scene" "run folder written"
expect_exit 2 "U steps upwards" $VFB run $S/umf.scene --out "$TMP/bad2" --set dem.umf_u_end_over_umf=5
expect_stderr "umf_u_end_over_umf" "upward-steps message"
finish
