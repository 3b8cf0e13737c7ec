set terminal svg size 900,520 dynamic font 'sans,11'
if (!exists("outfile")) outfile = 'share_area_vs_width.svg'
set output outfile
set title 'ASAP7 converters (encoder + decoder per lane) as a share of the die'
set termoption noenhanced
set ylabel '% of die area'
set xlabel 'format (bits)'
set logscale y
set grid
set key outside right
set xtics rotate by -30
plot 'share_area_vs_width.dat' using 0:2:xtic(1) with linespoints title 'h100_sxm5_80gb', 'share_area_vs_width.dat' using 0:3:xtic(1) with linespoints title 'h200', 'share_area_vs_width.dat' using 0:4:xtic(1) with linespoints title 'rtx_2080_ti', 'share_area_vs_width.dat' using 0:5 with lines dashtype 2 title 'h100_sxm5_80gb configurable', 'share_area_vs_width.dat' using 0:6 with lines dashtype 2 title 'h200 configurable', 'share_area_vs_width.dat' using 0:7 with lines dashtype 2 title 'rtx_2080_ti configurable'
