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
