# gnuplot batch_gain.gp -> batch_gain.png (written by vapr simulate; `gnuplot -e "outfile='x.png'" batch_gain.gp` names another output)
set terminal pngcairo size 1100,480 noenhanced font ',10'
if (!exists("outfile")) outfile = 'batch_gain.png'
set output outfile
set multiplot layout 1,1
set logscale x
set xlabel 'IK seeds of the trace (batch_gain.csv lists its TO seeds)'
set ylabel 'predicted whole-run speedup over FP32'
set grid
set yrange [*<0.99:1.06<*]
set key outside right top
set arrow 1 from graph 0, first 1.05 to graph 1, first 1.05 nohead dt 2 lc rgb '#aa0000'
set title 'vapr simulate: vapr_default against batch size (box_panda; dashed line: 5% gain)'
plot 'batch_gain.dat' index 0 using 1:3 with linespoints lc 1 dt 1 title 'h100_sxm5_80gb lsu', 'batch_gain.dat' index 1 using 1:3 with linespoints lc 1 dt 2 title 'h100_sxm5_80gb sm', 'batch_gain.dat' index 2 using 1:3 with linespoints lc 2 dt 1 title 'h200 lsu', 'batch_gain.dat' index 3 using 1:3 with linespoints lc 2 dt 2 title 'h200 sm', 'batch_gain.dat' index 4 using 1:3 with linespoints lc 3 dt 1 title 'jetson_agx_orin_15w lsu', 'batch_gain.dat' index 5 using 1:3 with linespoints lc 3 dt 2 title 'jetson_agx_orin_15w sm', 'batch_gain.dat' index 6 using 1:3 with linespoints lc 4 dt 1 title 'jetson_agx_orin_maxn lsu', 'batch_gain.dat' index 7 using 1:3 with linespoints lc 4 dt 2 title 'jetson_agx_orin_maxn sm', 'batch_gain.dat' index 8 using 1:3 with linespoints lc 5 dt 1 title 'rtx_2080_ti lsu', 'batch_gain.dat' index 9 using 1:3 with linespoints lc 5 dt 2 title 'rtx_2080_ti sm'
unset multiplot
