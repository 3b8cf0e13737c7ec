set terminal svg size 800,500 dynamic font 'sans,11'
if (!exists("outfile")) outfile = 'fixed_vs_configurable.svg'
set output outfile
set title 'ASAP7: one configurable unit vs the fixed units it replaces'
set ylabel 'area (um^2)'
set style data histograms
set style histogram rowstacked
set style fill solid 0.7 border -1
set boxwidth 0.6
set key top left
set grid y
plot 'fixed_units.dat' using 2:xtic(1) title 'fixed encode', '' using 3 title 'fixed decode', newhistogram '', 'configurable.dat' using 2:xtic(1) title 'total'
