# speed against accuracy of the column (vfb tradeoff models/column1d/vibrated-srivastava.scene)
# edit and rerun in this folder: gnuplot column1d-tradeoff.gp (draws column1d-tradeoff.png)
set terminal pngcairo size 800,560 font ',11'
set output 'column1d-tradeoff.png'
set logscale xy
set xlabel 'wall time [s]'
set ylabel 'L1 error of {/Symbol e}_s(z,t) over the last cycle'
set grid
set key outside right
set format y '10^{%L}'
plot 'column1d-tradeoff.dat' index 0 u 3:($5 > 0 ? $5 : 1/0) w lp pt 7 lw 2 t 'N = 25', \
     'column1d-tradeoff.dat' index 1 u 3:($5 > 0 ? $5 : 1/0) w lp pt 7 lw 2 t 'N = 50', \
     'column1d-tradeoff.dat' index 2 u 3:($5 > 0 ? $5 : 1/0) w lp pt 7 lw 2 t 'N = 100', \
     'column1d-tradeoff.dat' index 3 u 3:($5 > 0 ? $5 : 1/0) w lp pt 7 lw 2 t 'N = 200', \
     'column1d-tradeoff.dat' index 4 u 3:($5 > 0 ? $5 : 1/0) w lp pt 7 lw 2 t 'N = 400'
