# plate pressure drop and bed height of each run (figS6-1mm); made by vfb tfm2d-figure
# edit and rerun in this folder: gnuplot figS6-1mm-series.gp (draws figS6-1mm-series.png)
set terminal pngcairo size 1000,700 font ',10'
set output 'figS6-1mm-series.png'
set multiplot layout 2,1
set xlabel 't [s]'
set ylabel 'plate dp / W'
set key outside
plot 'figS6-1mm-series-r0.dat' using 1:3 with lines title 'schaeffer', 'figS6-1mm-series-r1.dat' using 1:3 with lines title 'srivastava', 'figS6-1mm-series-r2.dat' using 1:3 with lines title 'proposed'
set ylabel 'bed height [mm]'
plot 'figS6-1mm-series-r0.dat' using 1:($5*1e3) with lines title 'schaeffer', 'figS6-1mm-series-r1.dat' using 1:($5*1e3) with lines title 'srivastava', 'figS6-1mm-series-r2.dat' using 1:($5*1e3) with lines title 'proposed'
unset multiplot
