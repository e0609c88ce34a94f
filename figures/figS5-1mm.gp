# figS5-1mm: eps_s maps, rows = frictional models, columns = phases over two cycles
# (t0 = 9.6 s, period 0.2 s, step period/4); made by vfb tfm2d-figure
# edit and rerun in this folder: gnuplot figS5-1mm.gp (draws figS5-1mm.png)
set terminal pngcairo size 1600,620 font ',10'
set output 'figS5-1mm.png'
set multiplot layout 3,8 margins 0.06,0.92,0.04,0.92 spacing 0.005,0.02 title 'figS5-1mm: solids fraction (TFM, vfb tfm2d)'
set cbrange [0:0.65]
set palette defined (0 'white', 0.3 '#9ecae1', 0.5 '#3182bd', 0.65 '#08306b')
unset xtics
unset ytics
unset colorbox
set size ratio 0.8
set xrange [0:200]
set yrange [0:160]
set title '0/4 T'
set ylabel 'schaeffer'
plot 'figS5-1mm-r0-c0.dat' using 1:2:3 with image notitle
set title '1/4 T'
unset ylabel
plot 'figS5-1mm-r0-c1.dat' using 1:2:3 with image notitle
set title '2/4 T'
unset ylabel
plot 'figS5-1mm-r0-c2.dat' using 1:2:3 with image notitle
set title '3/4 T'
unset ylabel
plot 'figS5-1mm-r0-c3.dat' using 1:2:3 with image notitle
set title '4/4 T'
unset ylabel
plot 'figS5-1mm-r0-c4.dat' using 1:2:3 with image notitle
set title '5/4 T'
unset ylabel
plot 'figS5-1mm-r0-c5.dat' using 1:2:3 with image notitle
set title '6/4 T'
unset ylabel
plot 'figS5-1mm-r0-c6.dat' using 1:2:3 with image notitle
set title '7/4 T'
unset ylabel
plot 'figS5-1mm-r0-c7.dat' using 1:2:3 with image notitle
unset title
set ylabel 'srivastava'
plot 'figS5-1mm-r1-c0.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r1-c1.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r1-c2.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r1-c3.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r1-c4.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r1-c5.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r1-c6.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r1-c7.dat' using 1:2:3 with image notitle
unset title
set ylabel 'proposed'
plot 'figS5-1mm-r2-c0.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r2-c1.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r2-c2.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r2-c3.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r2-c4.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r2-c5.dat' using 1:2:3 with image notitle
unset title
unset ylabel
plot 'figS5-1mm-r2-c6.dat' using 1:2:3 with image notitle
unset title
unset ylabel
set colorbox vertical user origin 0.93,0.1 size 0.015,0.7
plot 'figS5-1mm-r2-c7.dat' using 1:2:3 with image notitle
unset multiplot
