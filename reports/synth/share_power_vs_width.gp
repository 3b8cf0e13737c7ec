set terminal svg size 900,520 dynamic font 'sans,11'
if (!exists("outfile")) outfile = 'share_power_vs_width.svg'
set output outfile
set title 'ASAP7 encoders at full store rate as a share of the power budget'
set termoption noenhanced
set ylabel '% of board / module power'
set xlabel 'format (bits)'
set logscale y
set grid
set key outside right
set xtics rotate by -30
plot 'share_power_vs_width.dat' using 0:2:xtic(1) with linespoints title 'h100_sxm5_80gb', 'share_power_vs_width.dat' using 0:3:xtic(1) with linespoints title 'h200', 'share_power_vs_width.dat' using 0:4:xtic(1) with linespoints title 'jetson_agx_orin_15w', 'share_power_vs_width.dat' using 0:5:xtic(1) with linespoints title 'jetson_agx_orin_maxn', 'share_power_vs_width.dat' using 0:6:xtic(1) with linespoints title 'rtx_2080_ti'
