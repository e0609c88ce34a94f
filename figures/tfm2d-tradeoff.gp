# error against the finest run versus wall time (vfb tfm2d-tradeoff)
# edit and rerun in this folder: gnuplot tfm2d-tradeoff.gp (draws tfm2d-tradeoff.png)
set terminal pngcairo size 800,560 font ',10'
set output 'tfm2d-tradeoff.png'
set logscale xy
set xlabel 'wall time per simulated second [s]'
set ylabel 'relative error vs finest grid'
set key top right
set grid
plot 'tfm2d-tradeoff.dat' every ::0::1 using 2:($9+1e-6):(sprintf('%g mm',$1)) with labels offset 0,1 notitle, \
     '' every ::0::1 using 2:($9+1e-6) with linespoints title 'bed height', \
     '' every ::0::1 using 2:($10+1e-6) with linespoints title 'dp at 5 Hz', \
     '' every ::0::1 using 2:($11+1e-6) with linespoints title 'bubble fraction', \
     '' every ::0::1 using 2:($12+1e-6) with linespoints title 'bubbles per frame', \
     '' every ::0::1 using 2:($13+1e-6) with linespoints title 'D_b', \
     '' every ::0::1 using 2:($14+1e-6) with linespoints title 'lambda_H'
