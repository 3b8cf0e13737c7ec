# gnuplot speedups.gp -> speedups.png (written by vapr simulate; `gnuplot -e "outfile='x.png'" speedups.gp` names another output)
if (!exists("outfile")) outfile = 'speedups.png'
set terminal pngcairo size 1100,3360 noenhanced font ',10'
set output outfile
set multiplot layout 8,1
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set ylabel 'predicted speedup over FP32'
set yrange [0:*]
set grid ytics
set key outside right top
set xtics rotate by -25 scale 0
set bmargin 6
set arrow 1 from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb '#555555'
set title 'vapr simulate: search-bookshelf_small_panda (lsu placement), speedup per device'
plot 'speedups.dat' index 0 using 2:xtic(1) title 'whole run', '' index 0 using 3 title 'ik', '' index 0 using 4 title 'geometric', '' index 0 using 5 title 'trajopt'
set title 'vapr simulate: search-bookshelf_tall_panda (lsu placement), speedup per device'
plot 'speedups.dat' index 1 using 2:xtic(1) title 'whole run', '' index 1 using 3 title 'ik', '' index 1 using 4 title 'geometric', '' index 1 using 5 title 'trajopt'
set title 'vapr simulate: search-bookshelf_thin_panda (lsu placement), speedup per device'
plot 'speedups.dat' index 2 using 2:xtic(1) title 'whole run', '' index 2 using 3 title 'ik', '' index 2 using 4 title 'geometric', '' index 2 using 5 title 'trajopt'
set title 'vapr simulate: search-box_panda (lsu placement), speedup per device'
plot 'speedups.dat' index 3 using 2:xtic(1) title 'whole run', '' index 3 using 3 title 'ik', '' index 3 using 4 title 'geometric', '' index 3 using 5 title 'trajopt'
set title 'vapr simulate: search-box_panda_flipped (lsu placement), speedup per device'
plot 'speedups.dat' index 4 using 2:xtic(1) title 'whole run', '' index 4 using 3 title 'ik', '' index 4 using 4 title 'geometric', '' index 4 using 5 title 'trajopt'
set title 'vapr simulate: search-cage_panda (lsu placement), speedup per device'
plot 'speedups.dat' index 5 using 2:xtic(1) title 'whole run', '' index 5 using 3 title 'ik', '' index 5 using 4 title 'geometric', '' index 5 using 5 title 'trajopt'
set title 'vapr simulate: search-table_pick_panda (lsu placement), speedup per device'
plot 'speedups.dat' index 6 using 2:xtic(1) title 'whole run', '' index 6 using 3 title 'ik', '' index 6 using 4 title 'geometric', '' index 6 using 5 title 'trajopt'
set title 'vapr simulate: search-table_under_pick_panda (lsu placement), speedup per device'
plot 'speedups.dat' index 7 using 2:xtic(1) title 'whole run', '' index 7 using 3 title 'ik', '' index 7 using 4 title 'geometric', '' index 7 using 5 title 'trajopt'
unset multiplot
