# gnuplot trade_pareto.gp -> trade_pareto.png (written by vapr trade)
if (!exists("outfile")) outfile = 'trade_pareto.png'
set terminal pngcairo size 1000,650 noenhanced font ',10'
set output outfile
set title 'Predicted whole-run speedup (h100_sxm5_80gb) against success on the search problems'
set xlabel 'success rate on the search problems'
set ylabel 'predicted speedup over FP32 (h100_sxm5_80gb, bytes only)'
set grid
set key off
set offsets 0.02, 0.06, 0, 0
plot 'trade_pareto.dat' using 1:2 with points pt 7 ps 1.2, '' using 1:2:4 with labels offset 0,1 font ',8'
