# Delta p against U while U is lowered (vfb column1d)
# edit and rerun in this folder: gnuplot umf.gp (draws column1d-umf.png)
set terminal pngcairo size 800,560 font ',11'
set output 'column1d-umf.png'
set xlabel 'U [m/s]'
set ylabel '{/Symbol D}p / W'
set key bottom right
set grid
set yrange [0:1.3]
set xrange [0:*]
umf = 0.042509; c0 = 1.51376; c1 = 33583; w = 1429.12
$points << EOD
0.0423348 1.1 Ergun
0.0461939 1.1 Wen-Yu
EOD
set arrow from umf, graph 0 to umf, graph 1 nohead dt 2 lc rgb 'black'
set label sprintf('U_{mf} = %.4f m/s', umf) at umf, 0.3 offset 1,0
plot 'column1d-umf.dat' u 1:3 w l lw 2 t '{/Symbol D}p(U), proposed', (x > 0.3*umf && x < 1.2*umf) ? (c0 + c1*x)/w : 1/0 w l dt 3 lw 2 lc rgb 'gray40' t 'fixed-bed line', 1 w l dt 2 lc rgb 'gray60' t 'W', $points u 1:2:3 w labels point pt 7 offset 0,1 t 'Ergun at {/Symbol e}_{s,mf} = 0.6263, Wen-Yu'
