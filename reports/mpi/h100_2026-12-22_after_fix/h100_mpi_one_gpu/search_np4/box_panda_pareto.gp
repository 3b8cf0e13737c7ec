# gnuplot box_panda_pareto.gp  ->  box_panda_pareto.png
set terminal pngcairo size 900,600
if (!exists("outfile")) outfile = 'box_panda_pareto.png'
set output outfile
set xlabel 'total bits of the five tensors'
set ylabel 'success drop below FP32 (% of problems)'
set key top right
set grid
set title 'vapr search: box_panda (cuda:NVIDIA H100 80GB HBM3)' noenhanced
plot 'box_panda_pareto.dat' index 0 using 1:2 with points pt 7 ps 0.6 title 'evaluated', 'box_panda_pareto.dat' index 1 using 1:2 with linespoints lw 2 pt 5 title 'Pareto front'
