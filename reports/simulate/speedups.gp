# gnuplot speedups.gp -> speedups.png (written by vapr simulate; `gnuplot -e "outfile='x.png'" speedups.gp` names another output)
set terminal pngcairo size 1100,420 noenhanced font ',10'
if (!exists("outfile")) outfile = 'speedups.png'
set output outfile
set multiplot layout 1,1
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set ylabel 'predicted gain over FP32 (%, speedup - 1)'
set yrange [-0.266652:2.48875]
set grid ytics
set key outside right top
set xtics rotate by -25 scale 0
set bmargin 6
set arrow 1 from graph 0, first 0 to graph 1, first 0 nohead lc rgb '#333333'
set title 'vapr simulate: vapr_default (lsu placement), predicted gain per device (speedups.csv)'
plot 'speedups.dat' index 0 using (100*($2-1)):xtic(1) title 'whole run', '' index 0 using (100*($3-1)) title 'ik', '' index 0 using (100*($4-1)) title 'geometric', '' index 0 using (100*($5-1)) title 'trajopt'
unset multiplot
