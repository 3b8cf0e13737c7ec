set terminal svg size 800,500 dynamic font 'sans,11'
set grid
set key top left
set xlabel 'code width (bits)'
if (!exists("outfile")) outfile = 'area_vs_width.svg'
set output outfile
set title 'ASAP7 converter area vs width (Yosys+ABC)'
set ylabel 'area (um^2)'
plot 'asap7_units.dat' using ($1==0?$2:1/0):3 with points pt 7 title 'encode FP32->FPn', '' using ($1==1?$2:1/0):3 with points pt 5 title 'decode FPn->FP32'
