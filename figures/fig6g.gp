# Fig. 6G of Guo et al. (PNAS 2021): frictional solids pressure against eps_s
# for the three models; written by `vfb closures`.
# edit and rerun in this folder: gnuplot fig6g.gp (draws fig6g.png)
set terminal pngcairo size 900,650 enhanced font 'Sans,12'
set output 'fig6g.png'
set logscale y
set format y '10^{%T}'
set xrange [0.45:0.66]
set yrange [1e-2:1e10]
set xlabel 'solids fraction {/Symbol e}_s'
set ylabel 'frictional solids pressure p_s^f (Pa)'
set key top left box opaque
set grid xtics ytics mytics lc rgb '#dddddd'
eps_minf = 0.5; eps_md = 0.62; eps_max = 0.63
set arrow 1 from eps_minf, graph 0 to eps_minf, graph 1 nohead dt 2 lc rgb 'gray30'
set arrow 2 from eps_md, graph 0 to eps_md, graph 1 nohead dt 2 lc rgb 'gray30'
set arrow 3 from eps_max, graph 0 to eps_max, graph 1 nohead dt 3 lc rgb 'gray30'
set label 1 '{/Symbol e}_{s,minf}' at eps_minf, graph 0.04 offset 0.5,0
set label 2 '{/Symbol e}_{s,max}-{/Symbol d}' at eps_md, graph 0.04 right offset -0.5,0
set label 3 '{/Symbol e}_{s,max}' at eps_max, graph 0.10 offset 0.5,0
pos(y) = (y > 0 ? y : 1/0)
plot 'fig6g.dat' u 1:(pos($2)) w l lw 2.5 lc rgb '#1f77b4' t 'Schaeffer', \
     ''          u 1:(pos($3)) w l lw 2.5 lc rgb '#ff7f0e' t 'Srivastava-Sundaresan', \
     ''          u 1:(pos($4)) w l lw 2.5 lc rgb '#2ca02c' t 'proposed (Eq. S1)'
