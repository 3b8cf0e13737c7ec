set terminal svg size 800,500 dynamic font 'sans,11'
set grid
set key top left
set xlabel 'code width (bits)'
if (!exists("outfile")) outfile = 'delay_vs_width.svg'
set output outfile
set title 'ASAP7 converter delay vs width (OpenSTA)'
set ylabel 'critical path (ps)'
plot 'asap7_units.dat' using ($1==0?$2:1/0):4 with points pt 7 title 'encode', '' using ($1==1?$2:1/0):4 with points pt 5 title 'decode'
