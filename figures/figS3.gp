# SI Fig. S3 from a vfb dem run (vfb dem-figure)
# edit and rerun in this folder: gnuplot figS3.gp (draws figS3.png)
set terminal pngcairo size 1600,1100 font ',11'
set output 'figS3.png'
set multiplot title 'DEM slab, f = 5 Hz, A = 8 mm: contact force / weight'
set logscale cb
set cbrange [0.1:30]
set palette defined (0 'navy', 1 'blue', 2 'cyan', 3 'yellow', 4 'red')
set size ratio -1
unset key
set origin 0,0.655
set size 0.25,0.31
set title 't = 0.050 s (phase 0 deg)'
set xrange [0:8]
set yrange [0:14.6006]
set xlabel ''
set ylabel 'z (mm)'
unset colorbox
plot 'figS3_0.dat' using 1:2:3:4 with circles fill solid noborder lc palette
set origin 0.25,0.655
set size 0.25,0.31
set title 't = 0.100 s (phase 90 deg)'
set xrange [0:8]
set yrange [0:14.6006]
set xlabel ''
set ylabel 'z (mm)'
unset colorbox
plot 'figS3_1.dat' using 1:2:3:4 with circles fill solid noborder lc palette
set origin 0.5,0.655
set size 0.25,0.31
set title 't = 0.150 s (phase 180 deg)'
set xrange [0:8]
set yrange [0:14.6006]
set xlabel ''
set ylabel 'z (mm)'
unset colorbox
plot 'figS3_2.dat' using 1:2:3:4 with circles fill solid noborder lc palette
set origin 0.75,0.655
set size 0.25,0.31
set title 't = 0.200 s (phase 270 deg)'
set xrange [0:8]
set yrange [0:14.6006]
set xlabel ''
set ylabel 'z (mm)'
unset colorbox
plot 'figS3_3.dat' using 1:2:3:4 with circles fill solid noborder lc palette
set origin 0,0.345
set size 0.25,0.31
set title 't = 0.250 s (phase 0 deg)'
set xrange [0:8]
set yrange [0:14.6006]
set xlabel 'x (mm)'
set ylabel 'z (mm)'
unset colorbox
plot 'figS3_4.dat' using 1:2:3:4 with circles fill solid noborder lc palette
set origin 0.25,0.345
set size 0.25,0.31
set title 't = 0.300 s (phase 90 deg)'
set xrange [0:8]
set yrange [0:14.6006]
set xlabel 'x (mm)'
set ylabel 'z (mm)'
unset colorbox
plot 'figS3_5.dat' using 1:2:3:4 with circles fill solid noborder lc palette
set origin 0.5,0.345
set size 0.25,0.31
set title 't = 0.350 s (phase 180 deg)'
set xrange [0:8]
set yrange [0:14.6006]
set xlabel 'x (mm)'
set ylabel 'z (mm)'
unset colorbox
plot 'figS3_6.dat' using 1:2:3:4 with circles fill solid noborder lc palette
set origin 0.75,0.345
set size 0.25,0.31
set title 't = 0.400 s (phase 270 deg)'
set xrange [0:8]
set yrange [0:14.6006]
set xlabel 'x (mm)'
set ylabel 'z (mm)'
set colorbox
plot 'figS3_7.dat' using 1:2:3:4 with circles fill solid noborder lc palette
unset colorbox
set size noratio
set origin 0.03,0.0
set size 0.94,0.33
unset logscale cb
set title 'gas pressure drop / bed weight and bed height'
set xrange [*:*]
set yrange [*:*]
set xlabel 't (s)'
set ylabel 'dp / W_0 (static bed weight)'
set y2label 'h_{bed} (mm)'
set ytics nomirror
set y2tics
set key top right
plot 'figS3_series.dat' using 1:($8/$9) with lines lw 2 title 'dp_{gas} / W_0', \
     '' using 1:($4*1e3) axes x1y2 with lines lw 2 title 'h_{bed}'
unset multiplot
