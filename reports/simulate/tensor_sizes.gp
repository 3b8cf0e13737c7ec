# gnuplot tensor_sizes.gp -> tensor_sizes.png (written by vapr simulate; `gnuplot -e "outfile='x.png'" tensor_sizes.gp` names another output)
set terminal pngcairo size 1200,800 noenhanced font ',10'
if (!exists("outfile")) outfile = 'tensor_sizes.png'
set output outfile
set logscale xy
set xlabel 'seeds of the phase (IK: ik_seeds, trajopt: to_seeds)'
set ylabel 'bytes (MiB)'
set grid
set key outside right top font ',8'
set title 'vapr simulate: tensor sizes against seeds, L2 of each device marked'
set arrow 1 from graph 0, first 4 to graph 1, first 4 nohead dt 2 lw 1.5 lc rgb '#aa0000'
set label 1 'L2 4 MiB: jetson_agx_orin_15w, jetson_agx_orin_maxn' at graph 0.99, first 4 right offset 0,-0.9 font ',8' tc rgb '#aa0000' front
set arrow 2 from graph 0, first 5.5 to graph 1, first 5.5 nohead dt 2 lw 1.5 lc rgb '#aa0000'
set label 2 'L2 5.5 MiB: rtx_2080_ti' at graph 0.01, first 5.5 left offset 0,0.9 font ',8' tc rgb '#aa0000' front
set arrow 3 from graph 0, first 50 to graph 1, first 50 nohead dt 2 lw 1.5 lc rgb '#aa0000'
set label 3 'L2 50 MiB: h100_sxm5_80gb' at graph 0.99, first 50 right offset 0,-0.9 font ',8' tc rgb '#aa0000' front
set arrow 4 from graph 0, first 60 to graph 1, first 60 nohead dt 2 lw 1.5 lc rgb '#aa0000'
set label 4 'L2 60 MiB: h200' at graph 0.01, first 60 left offset 0,0.9 font ',8' tc rgb '#aa0000' front
plot 'tensor_sizes.dat' index 0 using 1:2 with lines dt 3 lw 1 title 'ik out_spheres (FP32)', \
     'tensor_sizes.dat' index 1 using 1:2 with lines dt 3 lw 1 title 'ik grad_out_spheres (FP32)', \
     'tensor_sizes.dat' index 2 using 1:2 with lines dt 3 lw 1 title 'ik out_vec (FP32)', \
     'tensor_sizes.dat' index 3 using 1:2 with lines dt 3 lw 1 title 'ik closest_pt (FP32)', \
     'tensor_sizes.dat' index 4 using 1:2 with lines dt 3 lw 1 title 'trajopt out_spheres (FP32)', \
     'tensor_sizes.dat' index 5 using 1:2 with lines dt 3 lw 1 title 'trajopt grad_out_spheres (FP32)', \
     'tensor_sizes.dat' index 6 using 1:2 with lines dt 3 lw 1 title 'trajopt out_vec (FP32)', \
     'tensor_sizes.dat' index 7 using 1:2 with lines dt 3 lw 1 title 'trajopt closest_pt (FP32)', \
     'tensor_sizes.dat' index 8 using 1:2 with lines dt 3 lw 1 title 'trajopt closest_pt_swept (FP32)', \
     'tensor_sizes.dat' index 9 using 1:2 with lines lw 3 title 'ik all tensors, FP32', \
     'tensor_sizes.dat' index 10 using 1:2 with lines lw 3 title 'ik all tensors, vapr_default', \
     'tensor_sizes.dat' index 11 using 1:2 with lines lw 3 title 'trajopt all tensors, FP32', \
     'tensor_sizes.dat' index 12 using 1:2 with lines lw 3 title 'trajopt all tensors, vapr_default', \
     'tensor_sizes.dat' index 13 using 1:2 with points pt 7 ps 1.2 lc rgb 'black' title 'traces (FP32, per phase)'
