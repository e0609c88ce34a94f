# Frictional viscosity of the three models (columns of closures.dat),
# written by `vfb closures`.
# edit and rerun in this folder: gnuplot closures-mu.gp (draws closures-mu.png)
set terminal pngcairo size 900,650 enhanced font 'Sans,12'
set output 'closures-mu.png'
set logscale y
set format y '10^{%T}'
set xrange [0.45:0.66]
set yrange [1e-6:1e8]
set xlabel 'solids fraction {/Symbol e}_s'
set ylabel 'frictional viscosity {/Symbol m}_s^f (Pa s)'
set key top left box opaque
pos(y) = (y > 0 ? y : 1/0)
plot 'closures.dat' u 1:(pos($10)) w l lw 2.5 t 'Schaeffer (capped at 100 Pa s)', \
     '' u 1:(pos($12)) w l lw 2.5 t 'Srivastava-Sundaresan', \
     '' u 1:(pos($14)) w l lw 2.5 t 'proposed'
