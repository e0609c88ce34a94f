#!/usr/bin/env bash
# Figures of the dem stage (make figures):
#   figures/figS3.png        SI Fig. S3 from models/dem/figS3.scene (minutes)
#   figures/dem-tradeoff.png the time step / stiffness trade-off (a few minutes)
# Usage: figures.sh VFB BUILD_DIR [figS3|tradeoff|all]
set -u
VFB=$1; B=$2/dem-figures; WHAT=${3:-all}
mkdir -p "$B" figures

if [ "$WHAT" = all ] || [ "$WHAT" = figS3 ]; then
  $VFB run models/dem/figS3.scene --out "$B/figS3" --quiet || exit 1
  $VFB dem-figure "$B/figS3" || exit 1
  cp "$B/figS3/figS3.png" "$B/figS3/figS3.gp" "$B/figS3"/figS3_*.dat figures/
  cp "$B/figS3/series.dat" figures/figS3_series.dat
  sed -i "s|'series.dat'|'figS3_series.dat'|" figures/figS3.gp
fi

if [ "$WHAT" = all ] || [ "$WHAT" = tradeoff ]; then
  # A vibrated slab (600 beads, 2.5 x 2 mm, f = 5 Hz, A = 8 mm, no gas), one
  # cycle after 50 ms of settling from the lattice. (a) Young's modulus E from
  # 1e5 to 1e7 Pa, each at dt = 0.1 t_R(E); (b) E = 1e6 Pa (Table S2) at dt =
  # 0.02 .. 0.25 t_R. Errors of the cycle-mean bed height and of the mean
  # largest contact force over weight against the stiffest (a) or the finest
  # (b) run.
  R=models/dem/settle.scene
  common=(--quiet --set dem.setup=lattice --set dem.particles=600 --set domain.width=0.0025
          --set vibration.frequency=5 --set vibration.amplitude=8e-3 --set run.t_end=0.25
          --set dem.average_window=0.2 --set output.fields=false --set dem.particle_snapshots=false
          --set dem.dt_max_rayleigh=0.3)
  # t_R of Table S2 beads at E = 1e6 Pa: 3.20e-5 s; t_R ~ E^(-1/2)
  dat="$B/tradeoff.dat"
  echo "# series E_Pa dt_s dt_over_tR steps_per_s h_mean_m fow_max_mean fow_mean" > "$dat"
  for E in 1e7 3e6 1e6 3e5 1e5; do
    dt=$(awk -v e="$E" 'BEGIN{printf "%.4g", 0.1*3.2e-5*sqrt(1e6/e)}')
    d="$B/E$E"; $VFB run $R --out "$d" "${common[@]}" --set material.young_modulus=$E --set dem.dt=$dt || exit 1
    echo "E $E $dt 0.1 $(awk -v t="$dt" 'BEGIN{print 1/t}') $(sed -n 's/^bed_height_mean_m = //p' $d/summary.txt) $(sed -n 's/^force_over_weight_max_mean = //p' $d/summary.txt) $(sed -n 's/^force_over_weight_mean = //p' $d/summary.txt)" >> "$dat"
  done
  for f in 0.02 0.05 0.1 0.15 0.25; do
    dt=$(awk -v f="$f" 'BEGIN{printf "%.4g", f*3.2e-5}')
    d="$B/dt$f"; $VFB run $R --out "$d" "${common[@]}" --set dem.dt=$dt || exit 1
    echo "dt 1e6 $dt $f $(awk -v t="$dt" 'BEGIN{print 1/t}') $(sed -n 's/^bed_height_mean_m = //p' $d/summary.txt) $(sed -n 's/^force_over_weight_max_mean = //p' $d/summary.txt) $(sed -n 's/^force_over_weight_mean = //p' $d/summary.txt)" >> "$dat"
  done
  # errors against the references (E = 1e7 Pa for (a), dt = 0.02 t_R for (b))
  awk 'NR==1{print $0, "err_h_pct err_fmax_pct"; next}
       $1=="E" && $2==1e7 {hE=$6; fE=$7} $1=="dt" && $4==0.02 {hd=$6; fd=$7} {row[NR]=$0; s[NR]=$1; h[NR]=$6; f[NR]=$7}
       END{for (i=2;i<=NR;i++){ if (s[i]=="E"){rh=hE; rf=fE} else {rh=hd; rf=fd}
            printf "%s %.4g %.4g\n", row[i], 100*(h[i]-rh)/rh, 100*(f[i]-rf)/rf}}' "$dat" > "$B/dem-tradeoff.dat"
  cat > "$B/dem-tradeoff.gp" <<'GP'
# The DEM time step / stiffness trade-off (vfb dem): edit and rerun with `gnuplot dem-tradeoff.gp`
set terminal pngcairo size 1200,500 font ',11'
set output 'dem-tradeoff.png'
set multiplot layout 1,2 title 'vibrated slab (600 beads, f = 5 Hz, A = 8 mm): error against the stiffest / finest run'
set logscale x
set xlabel 'time step dt (s)'
set ylabel 'error of the cycle-mean bed height (%)'
set key top left
set grid
plot 'dem-tradeoff.dat' using ($1 eq "E" ? $3 : 1/0):9 with linespoints pt 7 lw 2 title 'E varied, dt = 0.1 t_R(E)', \
     '' using ($1 eq "E" ? $3 : 1/0):9:(sprintf("%.0e Pa", $2)) with labels offset 0,1 notitle, \
     '' using ($1 eq "dt" ? $3 : 1/0):9 with linespoints pt 5 lw 2 title 'E = 1e6 Pa, dt = 0.02-0.25 t_R'
set ylabel 'error of the mean largest contact force / weight (%)'
plot 'dem-tradeoff.dat' using ($1 eq "E" ? $3 : 1/0):10 with linespoints pt 7 lw 2 title 'E varied, dt = 0.1 t_R(E)', \
     '' using ($1 eq "E" ? $3 : 1/0):10:(sprintf("%.0e Pa", $2)) with labels offset 0,1 notitle, \
     '' using ($1 eq "dt" ? $3 : 1/0):10 with linespoints pt 5 lw 2 title 'E = 1e6 Pa, dt = 0.02-0.25 t_R'
unset multiplot
GP
  (cd "$B" && gnuplot dem-tradeoff.gp) || exit 1
  cp "$B/dem-tradeoff.png" "$B/dem-tradeoff.gp" "$B/dem-tradeoff.dat" figures/
  cat "$B/dem-tradeoff.dat"
fi
echo "dem figures written to figures/"
