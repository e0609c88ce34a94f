# eps_s(z,t) of the vibrated column, frictional models side by side on one
# colour scale; under each, the plate pressure drop over W and the bed
# surface (vfb column1d-compare)
# edit and rerun in this folder: gnuplot column1d-pulsed.gp (draws column1d-pulsed.png)
set terminal pngcairo size 1200,760 font ',11'
set output 'column1d-pulsed.png'
set palette defined (0 'white', 0.15 '#fde725', 0.35 '#5ec962', 0.5 '#21918c', 0.58 '#3b528b', 0.65 '#440154')
set multiplot
set xrange [1:1.4]
set cbrange [0:0.65]
unset colorbox
set xtics 0.1
set lmargin at screen 0.0800
set rmargin at screen 0.3467
set tmargin at screen 0.93
set bmargin at screen 0.42
set title 'schaeffer'
set yrange [0:0.16]
unset xlabel
set format x ''
set ylabel 'z [m]'
set format y '%g'
plot 'column1d-pulsed-schaeffer-map.dat' u 1:2:3 w image notitle
unset title
unset colorbox
set tmargin at screen 0.38
set bmargin at screen 0.08
set format x '%g'
set xlabel 't [s]'
set yrange [0:2.2]
set ylabel '{/Symbol D}p / W'
set y2range [90:130]
set y2tics format ''
set ytics nomirror
set key top left font ',9'
set y2label ''
plot 'column1d-pulsed-schaeffer-series.dat' u 1:3 w l lw 2 t '{/Symbol D}p / W', '' u 1:($4*1e3) axes x1y2 w l lw 2 t 'surface [mm]'
unset y2tics
set ytics mirror
unset y2label
set lmargin at screen 0.3667
set rmargin at screen 0.6333
set tmargin at screen 0.93
set bmargin at screen 0.42
set title 'srivastava'
set yrange [0:0.16]
unset xlabel
set format x ''
set ylabel ''
set format y ''
plot 'column1d-pulsed-srivastava-map.dat' u 1:2:3 w image notitle
unset title
unset colorbox
set tmargin at screen 0.38
set bmargin at screen 0.08
set format x '%g'
set xlabel 't [s]'
set yrange [0:2.2]
set ylabel ''
set y2range [90:130]
set y2tics format ''
set ytics nomirror
set key top left font ',9'
set y2label ''
plot 'column1d-pulsed-srivastava-series.dat' u 1:3 w l lw 2 t '{/Symbol D}p / W', '' u 1:($4*1e3) axes x1y2 w l lw 2 t 'surface [mm]'
unset y2tics
set ytics mirror
unset y2label
set lmargin at screen 0.6533
set rmargin at screen 0.9200
set tmargin at screen 0.93
set bmargin at screen 0.42
set title 'proposed'
set yrange [0:0.16]
unset xlabel
set format x ''
set ylabel ''
set format y ''
set colorbox user origin screen 0.95, screen 0.42 size screen 0.015, screen 0.51
set cblabel '{/Symbol e}_s'
plot 'column1d-pulsed-proposed-map.dat' u 1:2:3 w image notitle
unset title
unset colorbox
set tmargin at screen 0.38
set bmargin at screen 0.08
set format x '%g'
set xlabel 't [s]'
set yrange [0:2.2]
set ylabel ''
set y2range [90:130]
set y2tics format '%g'
set ytics nomirror
set key top left font ',9'
set y2label 'surface [mm]'
plot 'column1d-pulsed-proposed-series.dat' u 1:3 w l lw 2 t '{/Symbol D}p / W', '' u 1:($4*1e3) axes x1y2 w l lw 2 t 'surface [mm]'
unset y2tics
set ytics mirror
unset y2label
unset multiplot
