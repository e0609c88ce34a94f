#!/usr/bin/env bash
# The grid study of the paper's continuum case (src/tfm2d/README.md,
# "Fidelity and the grid study"): Figs. S5 and S6 of the three frictional
# models at the paper's setup (models/tfm2d/figS5-*.scene, figS6-*.scene) on
# the cell sizes asked for, and the proposed Fig. S5 at several depths
# between the walls on the 2 mm grid; every run measured by `vfb analyze`
# with its frozen defaults, from t = 2 s (the start-up transient skipped), in
# segments of 50 frames (1 s: the mean and sd over 8 segments).
#
# Usage: fidelity.sh VFB RUN_DIR OUT_DIR "DX..." "DEPTH..." [T_END [NAME]]
#   DX in m (e.g. "0.004" for make figures, "0.004 0.002 0.001" for make
#   paper), DEPTH in m on the 2 mm grid (e.g. "0.005 0.01"; the 2 mm depth is
#   the grid study's own run; "" for none).
# FIDELITY_ANALYSE_ONLY=1 runs nothing and measures the runs that are there
# (an interrupted one up to where it stopped: its status and t_reached_s are
# in the table). Runs go two at a time on one thread each (FIDELITY_JOBS,
# default 2); a run
# folder whose summary says status = ok for the same t_end is kept (only
# analysed again), so an interrupted study resumes. Writes OUT_DIR/NAME.dat (NAME default
# tfm2d-fidelity; one row per run, gnuplot-readable), NAME.md (the README's
# table) and, from the .dat, NAME.png with its editable NAME.gp.
set -u
VFB=$1 RUNS=$2 OUT=$3 DXS=$4 DEPTHS=$5 T_END=${6:-10} NAME=${7:-tfm2d-fidelity}
JOBS=${FIDELITY_JOBS:-2}
mkdir -p "$RUNS" "$OUT"
key() { sed -n "s/^$2 = //p" "$1/summary.txt" 2>/dev/null | head -n 1; }

# the matrix: name scene dx depth
jobs=()
for dx in $DXS; do
  mm=$(awk -v d="$dx" 'BEGIN { printf "%g", d * 1e3 }')
  for fig in S5 S6; do
    for m in proposed schaeffer srivastava; do jobs+=("fig$fig-$m-${mm}mm-D2 fig$fig-$m $dx 0.002"); done
  done
done
for D in $DEPTHS; do
  Dmm=$(awk -v d="$D" 'BEGIN { printf "%g", d * 1e3 }')
  jobs+=("figS5-proposed-2mm-D$Dmm figS5-proposed 0.002 $D")
done

run_one() {
  set -- $1
  local d="$RUNS/$1"
  if [ -n "${FIDELITY_ANALYSE_ONLY:-}" ]; then
    [ -f "$d/summary.txt" ] || return 0
  elif ! { [ "$(key "$d" status)" = ok ] && [ "$(key "$d" t_reached_s)" = "$T_END" ]; }; then
    rm -rf "$d"
    OMP_NUM_THREADS=1 "$VFB" run "models/tfm2d/$2.scene" --set grid.dx="$3" --set domain.depth="$4" \
      --set run.t_end="$T_END" --set output.interval=0.02 --out "$d" --quiet >"$d.log" 2>&1
  fi
  "$VFB" analyze "$d" --from 2 --segment 50 --no-figure >"$d.analysis.log" 2>&1
}
export -f run_one key
export VFB RUNS T_END FIDELITY_ANALYSE_ONLY
printf '%s\n' "${jobs[@]}" | xargs -P "$JOBS" -I{} bash -c 'run_one "$@"' _ {}

dat="$OUT/$NAME.dat"
{
  echo "# tfm2d grid study: the paper's setup (quasi-2D, Johnson-Jackson walls, Theta PDE,"
  echo "# U_mf = 0.0423 m/s for every model), t_end = $T_END s, analysed from t = 2 s by vfb analyze"
  echo "# (each quantity the mean and sd over segments; nan where nothing was measured)"
  echo "# fig model dx_mm depth_mm d_b_mm d_b_sd u_b_m_s u_b_sd lambda_h_mm lambda_h_sd lambda_v_mm" \
    "lambda_v_sd r2_compact r2_sd r1_compact r1_sd lattice_index lattice_sd roughness_mm" \
    "roughness_sd dp_over_weight bubbles_per_frame structure status rejected_steps wall_s t_reached_s"
  for j in "${jobs[@]}"; do
    set -- $j
    d="$RUNS/$1"
    fig=${2%%-*}
    model=${2#*-}
    printf '%s %s %s %s' "$fig" "$model" "$(awk -v d="$3" 'BEGIN { printf "%g", d * 1e3 }')" \
      "$(awk -v d="$4" 'BEGIN { printf "%g", d * 1e3 }')"
    for k in d_b_mm d_b_mm_sd u_b_m_s u_b_m_s_sd lambda_h_mm lambda_h_mm_sd lambda_v_mm \
      lambda_v_mm_sd r2_compact r2_compact_sd r1_compact r1_compact_sd lattice_index \
      lattice_index_sd surface_roughness_mm surface_roughness_mm_sd dp_over_weight \
      bubbles_per_frame structure status rejected_steps wall_s t_reached_s; do
      v=$(key "$d" "$k")
      printf ' %s' "${v:-nan}"
    done
    echo
  done
} >"$dat"

# the README's table
awk 'BEGIN {
  print "| fig | model | dx mm | D mm | t s | D_b mm | u_b m/s | λ_H mm | λ_V mm | r2c | r1c | lattice index | roughness mm | dp/W | bubbles/frame | structure |"
  print "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
}
function pm(a, b) { return (a == "nan" ? "–" : sprintf("%.3g", a)) (b == "nan" || a == "nan" ? "" : sprintf(" ± %.2g", b)) }
!/^#/ && $24 == "nan" {
  printf "| %s | %s | %s | %s | – | not run | | | | | | | | | | |\n", $1, $2, $3, $4
  next
}
!/^#/ {
  printf "| %s | %s | %s | %s | %.3g | %s | %s | %s | %s | %s | %s | %s | %s | %.3f | %.3g | %s |\n", $1, $2, $3, $4, $27,
    pm($5, $6), pm($7, $8), pm($9, $10), pm($11, $12), pm($13, $14), pm($15, $16), pm($17, $18),
    pm($19, $20), $21, $22, $23
}' "$dat" >"$OUT/$NAME.md"

# the figure: the lattice index and D_b against the cell size, per figure and model
gp="$OUT/$NAME.gp"
sed "s/tfm2d-fidelity/$NAME/g" >"$gp" <<'EOF'
# tfm2d grid study (src/tfm2d/fidelity.sh): edit and rerun in this folder with
# gnuplot tfm2d-fidelity.gp (reads tfm2d-fidelity.dat, draws tfm2d-fidelity.png)
set terminal pngcairo size 1400,ROWS_PX font 'sans,11'
set output 'tfm2d-fidelity.png'
set multiplot layout ROWS,3 title "The paper's continuum case on 4, 2 and 1 mm cells (2 mm deep) and at 2, 5, 10 mm depth (2 mm cells)"
set key top left font ',9'
set grid
set logscale x 2
set xrange [0.8:5]
set xlabel 'cell size dx [mm]'
sel(f, m, D) = (strcol(1) eq f && strcol(2) eq m && $4 == D) ? 1 : 0
do for [f in "figS5 figS6"] {
  set title f.': lattice index r2c - r1c (compact bubbles)'
  set ylabel 'lattice index'
  plot for [m in "proposed schaeffer srivastava"] 'tfm2d-fidelity.dat' using ((sel(f, m, 2)) ? $3 : 1/0):17:18 with yerrorbars pointsize 1.5 title m
  set title f.': bubble diameter D_b'
  set ylabel 'D_b [mm]'
  plot for [m in "proposed schaeffer srivastava"] 'tfm2d-fidelity.dat' using ((sel(f, m, 2)) ? $3 : 1/0):5:6 with yerrorbars pointsize 1.5 title m
  set title f.': dp/W and surface roughness'
  set ylabel 'dp/W, roughness [mm]'
  plot for [m in "proposed schaeffer srivastava"] 'tfm2d-fidelity.dat' using ((sel(f, m, 2)) ? $3 : 1/0):21 with points pointsize 1.5 title m.' dp/W', \
       for [m in "proposed schaeffer srivastava"] 'tfm2d-fidelity.dat' using ((sel(f, m, 2)) ? $3 : 1/0):19 with points pointsize 1.5 title m.' roughness'
}
EOF
if [ -n "$DEPTHS" ]; then
  rows=3
  sed "s/tfm2d-fidelity/$NAME/g" >>"$gp" <<'EOF'
# the depth between the walls (figS5-proposed on the 2 mm grid)
unset logscale x
set xrange [1:11]
set xlabel 'depth between the walls D [mm]'
seld(v) = (strcol(1) eq 'figS5' && strcol(2) eq 'proposed' && $3 == 2) ? v : 1/0
set title 'figS5 proposed, 2 mm cells: lattice index against D'
set ylabel 'lattice index'
plot 'tfm2d-fidelity.dat' using (seld($4)):17:18 with yerrorbars pointsize 1.5 title 'proposed'
set title 'D_b and lambda_H against D'
set ylabel '[mm]'
plot 'tfm2d-fidelity.dat' using (seld($4)):5:6 with yerrorbars pointsize 1.5 title 'D_b', \
     '' using (seld($4)):9:10 with yerrorbars pointsize 1.5 title 'lambda_H'
set title 'bubbles per frame against D'
set ylabel 'bubbles per frame'
plot 'tfm2d-fidelity.dat' using (seld($4)):22 with points pointsize 1.5 title 'proposed'
EOF
else
  rows=2
fi
cat >>"$gp" <<'EOF'
unset multiplot
set output
EOF
sed -i "s/ROWS_PX/$((rows * 395))/; s/layout ROWS,/layout $rows,/" "$gp"
if command -v gnuplot >/dev/null; then (cd "$OUT" && gnuplot "$NAME.gp"); fi
echo "wrote $dat, $OUT/$NAME.md and $OUT/$NAME.png"
