#!/usr/bin/env bash
# The DEM time step / stiffness trade-off (figures/dem-tradeoff.png).
# A vibrated slab (600 beads, 2.5 x 2 mm, f = 5 Hz, A = 8 mm, no gas), every
# run from the same settled packing, one vibration cycle (0.2 s):
#   (a) Young's modulus E = 1e5 .. 1e7 Pa, each at dt = 0.1 t_R(E)
#       (t_R ~ E^-1/2: a softer bead allows a larger step);
#   (b) E = 1e6 Pa (Table S2) at dt = 0.02 .. 0.25 t_R.
# Errors of the cycle-mean bed height and of the mean largest contact force
# over weight against the stiffest run of (a) and the finest of (b).
# Usage: tradeoff.sh VFB OUTDIR
set -u
VFB=$1; B=$2
mkdir -p "$B"
R=models/dem/settle.scene
base=(--quiet --set domain.width=0.0025 --set output.fields=false --set dem.particle_snapshots=false)
if [ ! -s "$B/packing.csv" ]; then
  $VFB run --force $R --out "$B/prep" "${base[@]}" --set dem.setup=lattice --set dem.particles=600 --set run.t_end=0.06 || exit 1
  cp "$B/prep/particles.csv" "$B/packing.csv"
fi
common=("${base[@]}" --set dem.setup=file --set dem.particle_file="$B/packing.csv"
        --set vibration.frequency=5 --set vibration.amplitude=8e-3 --set run.t_end=0.2
        --set dem.average_window=0.2 --set dem.dt_max_rayleigh=0.3)
dat="$B/tradeoff.dat"
echo "# series E_Pa dt_s dt_over_tR steps_per_sim_s h_mean_m fow_max_mean fow_mean" > "$dat"
row() { echo "$1 $2 $3 $4 $(awk -v t="$3" 'BEGIN{print 1/t}') $(sed -n 's/^bed_height_mean_m = //p' $5/summary.txt) $(sed -n 's/^force_over_weight_max_mean = //p' $5/summary.txt) $(sed -n 's/^force_over_weight_mean = //p' $5/summary.txt)" >> "$dat"; }
for E in 1e7 3e6 1e6 3e5 1e5; do
  # t_R of Table S2 beads at E = 1e6 Pa: 3.20e-5 s
  dt=$(awk -v e="$E" 'BEGIN{printf "%.4g", 0.1*3.2e-5*sqrt(1e6/e)}')
  $VFB run --force $R --out "$B/E$E" "${common[@]}" --set material.young_modulus=$E --set dem.dt=$dt || exit 1
  row E $E $dt 0.1 "$B/E$E"
done
for f in 0.02 0.05 0.1 0.15 0.25; do
  dt=$(awk -v f="$f" 'BEGIN{printf "%.4g", f*3.2e-5}')
  $VFB run --force $R --out "$B/dt$f" "${common[@]}" --set dem.dt=$dt || exit 1
  row dt 1e6 $dt $f "$B/dt$f"
done
awk 'NR==1{print $0, "err_h_pct err_fmax_pct"; next}
     $1=="E" && $2==1e7 {hE=$6; fE=$7} $1=="dt" && $4==0.02 {hd=$6; fd=$7} {row[NR]=$0; s[NR]=$1; h[NR]=$6; f[NR]=$7}
     END{for (i=2;i<=NR;i++){ if (s[i]=="E"){rh=hE; rf=fE} else {rh=hd; rf=fd}
          printf "%s %.4g %.4g\n", row[i], 100*(h[i]-rh)/rh, 100*(f[i]-rf)/rf}}' "$dat" > "$B/dem-tradeoff.dat"
cat > "$B/dem-tradeoff.gp" <<'GP'
# The DEM time step / stiffness trade-off (vfb dem): edit and rerun with `gnuplot dem-tradeoff.gp`
set terminal pngcairo size 1200,500 font ',11'
set output 'dem-tradeoff.png'
set multiplot layout 1,2 title 'vibrated slab (600 beads, f = 5 Hz, A = 8 mm, one cycle from one packing): error against the stiffest / finest run'
set logscale x
set xlabel 'time step dt (s)'
set key bottom left
set format x '%.0e'
set grid
set ylabel 'error of the cycle-mean bed height (%)'
plot 'dem-tradeoff.dat' using (strcol(1) eq "E" ? $3 : 1/0):9 with linespoints pt 7 lw 2 title 'E varied, dt = 0.1 t_R(E)', \
     '' using (strcol(1) eq "E" ? $3 : 1/0):9:(sprintf("%.0e Pa", $2)) with labels offset 0,1 notitle, \
     '' using (strcol(1) eq "dt" ? $3 : 1/0):9 with linespoints pt 5 lw 2 title 'E = 1e6 Pa, dt = 0.02-0.25 t_R'
set ylabel 'error of the mean largest contact force / weight (%)'
plot 'dem-tradeoff.dat' using (strcol(1) eq "E" ? $3 : 1/0):10 with linespoints pt 7 lw 2 title 'E varied, dt = 0.1 t_R(E)', \
     '' using (strcol(1) eq "E" ? $3 : 1/0):10:(sprintf("%.0e Pa", $2)) with labels offset 0,1 notitle, \
     '' using (strcol(1) eq "dt" ? $3 : 1/0):10 with linespoints pt 5 lw 2 title 'E = 1e6 Pa, dt = 0.02-0.25 t_R'
unset multiplot
GP
(cd "$B" && gnuplot dem-tradeoff.gp) || exit 1
cat "$B/dem-tradeoff.dat"
