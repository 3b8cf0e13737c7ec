# gnuplot default_times.gp  ->  default_times.png
set terminal pngcairo size 900,600
set output 'default_times.png'
set logscale x
set xlabel 'planning time (ms)'
set ylabel 'fraction of problems'
set key bottom right
set title 'plan-bench: cuda:NVIDIA H100 80GB HBM3'
plot 'default_times.dat' index 0 with steps title 'fp32/default', 'default_times.dat' index 1 with steps title 'fp16/default'
