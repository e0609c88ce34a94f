# Frame 7 (t = 0.14 s) with the 15 counted bubbles outlined and numbered (vfb analyze).
# edit and rerun in this folder: gnuplot bubbles_frame.gp (draws bubbles_frame.png)
set terminal pngcairo size 900,1080 font ',10'
set output 'bubbles_frame.png'
set title 'frame 7, t = 0.14 s: 15 bubbles'
set xlabel 'x (mm)'
set ylabel 'z (mm)'
set size ratio -1
set xrange [0:100]
set yrange [0:120]
set cbrange [0:1]
set cblabel 'gas value'
set palette gray negative
set key outside bottom center horizontal
plot 'bubbles_frame.dat' using 1:2:3 with image notitle, \
     'bubbles_surface.dat' using 1:2 with lines lw 2 lc rgb '#2ca02c' title 'bed surface', \
     'bubbles_outline.dat' using 1:2 with points pt 5 ps 0.25 lc rgb '#d62728' title 'bubble edge', \
     'bubbles_labels.dat' using 1:2:(sprintf('%d', $3)) with labels tc rgb '#ffbf00' font ',9' notitle
