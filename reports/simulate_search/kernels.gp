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
plot 'kernels.dat' index 0 using 2:xtic(1) title 'FP32', '' index 0 using 3 title 'search-bookshelf_small_panda', '' index 0 using 4 title 'search-bookshelf_tall_panda', '' index 0 using 5 title 'search-bookshelf_thin_panda', '' index 0 using 6 title 'search-box_panda', '' index 0 using 7 title 'search-box_panda_flipped', '' index 0 using 8 title 'search-cage_panda', '' index 0 using 9 title 'search-table_pick_panda', '' index 0 using 10 title 'search-table_under_pick_panda'
set title 'h100_sxm5_80gb, seeds large'
plot 'kernels.dat' index 1 using 2:xtic(1) title 'FP32', '' index 1 using 3 title 'search-bookshelf_small_panda', '' index 1 using 4 title 'search-bookshelf_tall_panda', '' index 1 using 5 title 'search-bookshelf_thin_panda', '' index 1 using 6 title 'search-box_panda', '' index 1 using 7 title 'search-box_panda_flipped', '' index 1 using 8 title 'search-cage_panda', '' index 1 using 9 title 'search-table_pick_panda', '' index 1 using 10 title 'search-table_under_pick_panda'
set title 'h200, seeds default'
plot 'kernels.dat' index 2 using 2:xtic(1) title 'FP32', '' index 2 using 3 title 'search-bookshelf_small_panda', '' index 2 using 4 title 'search-bookshelf_tall_panda', '' index 2 using 5 title 'search-bookshelf_thin_panda', '' index 2 using 6 title 'search-box_panda', '' index 2 using 7 title 'search-box_panda_flipped', '' index 2 using 8 title 'search-cage_panda', '' index 2 using 9 title 'search-table_pick_panda', '' index 2 using 10 title 'search-table_under_pick_panda'
set title 'h200, seeds large'
plot 'kernels.dat' index 3 using 2:xtic(1) title 'FP32', '' index 3 using 3 title 'search-bookshelf_small_panda', '' index 3 using 4 title 'search-bookshelf_tall_panda', '' index 3 using 5 title 'search-bookshelf_thin_panda', '' index 3 using 6 title 'search-box_panda', '' index 3 using 7 title 'search-box_panda_flipped', '' index 3 using 8 title 'search-cage_panda', '' index 3 using 9 title 'search-table_pick_panda', '' index 3 using 10 title 'search-table_under_pick_panda'
set title 'jetson_agx_orin_15w, seeds default'
plot 'kernels.dat' index 4 using 2:xtic(1) title 'FP32', '' index 4 using 3 title 'search-bookshelf_small_panda', '' index 4 using 4 title 'search-bookshelf_tall_panda', '' index 4 using 5 title 'search-bookshelf_thin_panda', '' index 4 using 6 title 'search-box_panda', '' index 4 using 7 title 'search-box_panda_flipped', '' index 4 using 8 title 'search-cage_panda', '' index 4 using 9 title 'search-table_pick_panda', '' index 4 using 10 title 'search-table_under_pick_panda'
set title 'jetson_agx_orin_15w, seeds large'
plot 'kernels.dat' index 5 using 2:xtic(1) title 'FP32', '' index 5 using 3 title 'search-bookshelf_small_panda', '' index 5 using 4 title 'search-bookshelf_tall_panda', '' index 5 using 5 title 'search-bookshelf_thin_panda', '' index 5 using 6 title 'search-box_panda', '' index 5 using 7 title 'search-box_panda_flipped', '' index 5 using 8 title 'search-cage_panda', '' index 5 using 9 title 'search-table_pick_panda', '' index 5 using 10 title 'search-table_under_pick_panda'
set title 'jetson_agx_orin_maxn, seeds default'
plot 'kernels.dat' index 6 using 2:xtic(1) title 'FP32', '' index 6 using 3 title 'search-bookshelf_small_panda', '' index 6 using 4 title 'search-bookshelf_tall_panda', '' index 6 using 5 title 'search-bookshelf_thin_panda', '' index 6 using 6 title 'search-box_panda', '' index 6 using 7 title 'search-box_panda_flipped', '' index 6 using 8 title 'search-cage_panda', '' index 6 using 9 title 'search-table_pick_panda', '' index 6 using 10 title 'search-table_under_pick_panda'
set title 'jetson_agx_orin_maxn, seeds large'
plot 'kernels.dat' index 7 using 2:xtic(1) title 'FP32', '' index 7 using 3 title 'search-bookshelf_small_panda', '' index 7 using 4 title 'search-bookshelf_tall_panda', '' index 7 using 5 title 'search-bookshelf_thin_panda', '' index 7 using 6 title 'search-box_panda', '' index 7 using 7 title 'search-box_panda_flipped', '' index 7 using 8 title 'search-cage_panda', '' index 7 using 9 title 'search-table_pick_panda', '' index 7 using 10 title 'search-table_under_pick_panda'
set title 'rtx_2080_ti, seeds default'
plot 'kernels.dat' index 8 using 2:xtic(1) title 'FP32', '' index 8 using 3 title 'search-bookshelf_small_panda', '' index 8 using 4 title 'search-bookshelf_tall_panda', '' index 8 using 5 title 'search-bookshelf_thin_panda', '' index 8 using 6 title 'search-box_panda', '' index 8 using 7 title 'search-box_panda_flipped', '' index 8 using 8 title 'search-cage_panda', '' index 8 using 9 title 'search-table_pick_panda', '' index 8 using 10 title 'search-table_under_pick_panda'
set title 'rtx_2080_ti, seeds large'
plot 'kernels.dat' index 9 using 2:xtic(1) title 'FP32', '' index 9 using 3 title 'search-bookshelf_small_panda', '' index 9 using 4 title 'search-bookshelf_tall_panda', '' index 9 using 5 title 'search-bookshelf_thin_panda', '' index 9 using 6 title 'search-box_panda', '' index 9 using 7 title 'search-box_panda_flipped', '' index 9 using 8 title 'search-cage_panda', '' index 9 using 9 title 'search-table_pick_panda', '' index 9 using 10 title 'search-table_under_pick_panda'
unset multiplot
