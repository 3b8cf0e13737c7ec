# gnuplot table_under_pick_panda_pareto.gp  ->  table_under_pick_panda_pareto.png
set terminal pngcairo size 900,600
set output 'table_under_pick_panda_pareto.png'
set xlabel 'total bits of the five tensors'
set ylabel 'success drop below FP32 (% of problems)'
set key top right
set grid
set title 'vapr search: table_under_pick_panda (cuda:NVIDIA H100 80GB HBM3)' noenhanced
plot 'table_under_pick_panda_pareto.dat' index 0 using 1:2 with points pt 7 ps 0.6 title 'evaluated', 'table_under_pick_panda_pareto.dat' index 1 using 1:2 with linespoints lw 2 pt 5 title 'Pareto front'
