# gnuplot kernels.gp -> kernels.png (written by vapr simulate; `gnuplot -e "outfile='x.png'" kernels.gp` names another output)
if (!exists("outfile")) outfile = 'kernels.png'
set terminal pngcairo size 1400,1900 noenhanced font ',10'
set output outfile
set multiplot layout 5,2
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set ylabel 'time (ms), all invocations'
set yrange [0:*]
set grid ytics
set key top right
set xtics rotate by -35 scale 0 font ',8'
set title 'h100_sxm5_80gb, seeds default'
plot 'kernels.dat' index 0 using 2:xtic(1) title 'FP32', '' index 0 using 3 title 'vapr_default'
set title 'h100_sxm5_80gb, seeds large'
plot 'kernels.dat' index 1 using 2:xtic(1) title 'FP32', '' index 1 using 3 title 'vapr_default'
set title 'h200, seeds default'
plot 'kernels.dat' index 2 using 2:xtic(1) title 'FP32', '' index 2 using 3 title 'vapr_default'
set title 'h200, seeds large'
plot 'kernels.dat' index 3 using 2:xtic(1) title 'FP32', '' index 3 using 3 title 'vapr_default'
set title 'jetson_agx_orin_15w, seeds default'
plot 'kernels.dat' index 4 using 2:xtic(1) title 'FP32', '' index 4 using 3 title 'vapr_default'
set title 'jetson_agx_orin_15w, seeds large'
plot 'kernels.dat' index 5 using 2:xtic(1) title 'FP32', '' index 5 using 3 title 'vapr_default'
set title 'jetson_agx_orin_maxn, seeds default'
plot 'kernels.dat' index 6 using 2:xtic(1) title 'FP32', '' index 6 using 3 title 'vapr_default'
set title 'jetson_agx_orin_maxn, seeds large'
plot 'kernels.dat' index 7 using 2:xtic(1) title 'FP32', '' index 7 using 3 title 'vapr_default'
set title 'rtx_2080_ti, seeds default'
plot 'kernels.dat' index 8 using 2:xtic(1) title 'FP32', '' index 8 using 3 title 'vapr_default'
set title 'rtx_2080_ti, seeds large'
plot 'kernels.dat' index 9 using 2:xtic(1) title 'FP32', '' index 9 using 3 title 'vapr_default'
unset multiplot
