# tfm2d grid study (src/tfm2d/fidelity.sh): edit and rerun in this folder with
# gnuplot tfm2d-fidelity.gp (reads tfm2d-fidelity.dat, draws tfm2d-fidelity.png)
set terminal pngcairo size 1400,1185 font 'sans,11'
set output 'tfm2d-fidelity.png'
set multiplot layout 3,3 title "The paper's continuum case on 4, 2 and 1 mm cells (2 mm deep) and at 2, 5, 10 mm depth (2 mm cells)"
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
unset multiplot
set output
