# gnuplot kernels.gp -> kernels.png (written by vapr simulate; `gnuplot -e "outfile='x.png'" kernels.gp` names another output)
set terminal pngcairo size 1520,2300 noenhanced font ',10'
if (!exists("outfile")) outfile = 'kernels.png'
set output outfile
set multiplot layout 5,2
set style fill solid 0.8 border -1
set logscale x
set xlabel 'time (ms), all invocations (log scale)'
set grid xtics
set key below horizontal
set rmargin 12
set ytics scale 0 font ',8'
bar = 0.4
unset label
set title 'h100_sxm5_80gb, seeds default: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'trajopt:lbfgs_direction' 1, 'ik:world_collision' 2, 'trajopt:self_collision' 3, 'ik:self_collision' 4, 'trajopt:smoothness' 5, 'trajopt:forward_kinematics' 6, 'ik:lbfgs_direction' 7, 'trajopt:gradient_sum' 8, 'trajopt:backward_kinematics' 9, 'ik:forward_kinematics' 10, 'ik:backward_kinematics' 11, '19 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [1:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.00x' at graph 1.01, first 1 left font ',8'
set label 3 '1.00x' at graph 1.01, first 2 left font ',8'
set label 4 '1.00x' at graph 1.01, first 3 left font ',8'
set label 5 '1.00x' at graph 1.01, first 4 left font ',8'
set label 6 '1.00x' at graph 1.01, first 5 left font ',8'
set label 7 '1.00x' at graph 1.01, first 6 left font ',8'
set label 8 '1.00x' at graph 1.01, first 7 left font ',8'
set label 9 '1.00x' at graph 1.01, first 8 left font ',8'
set label 10 '1.00x' at graph 1.01, first 9 left font ',8'
set label 11 '1.00x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 1
plot 'kernels.dat' index 0 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 0 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'h100_sxm5_80gb, seeds large: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'ik:world_collision' 1, 'trajopt:self_collision' 2, 'trajopt:lbfgs_direction' 3, 'trajopt:forward_kinematics' 4, 'ik:self_collision' 5, 'ik:forward_kinematics' 6, 'trajopt:backward_kinematics' 7, 'trajopt:gradient_sum' 8, 'ik:backward_kinematics' 9, 'ik:gradient_sum' 10, 'ik:lbfgs_direction' 11, '12 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [0.1:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.00x' at graph 1.01, first 1 left font ',8'
set label 3 '1.01x' at graph 1.01, first 2 left font ',8'
set label 4 '1.00x' at graph 1.01, first 3 left font ',8'
set label 5 '1.02x' at graph 1.01, first 4 left font ',8'
set label 6 '1.00x' at graph 1.01, first 5 left font ',8'
set label 7 '1.00x' at graph 1.01, first 6 left font ',8'
set label 8 '1.00x' at graph 1.01, first 7 left font ',8'
set label 9 '1.07x' at graph 1.01, first 8 left font ',8'
set label 10 '1.00x' at graph 1.01, first 9 left font ',8'
set label 11 '1.01x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 0.1
plot 'kernels.dat' index 1 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 1 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'h200, seeds default: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'trajopt:lbfgs_direction' 1, 'ik:world_collision' 2, 'trajopt:self_collision' 3, 'ik:self_collision' 4, 'trajopt:smoothness' 5, 'trajopt:forward_kinematics' 6, 'ik:lbfgs_direction' 7, 'trajopt:gradient_sum' 8, 'trajopt:backward_kinematics' 9, 'ik:forward_kinematics' 10, 'ik:backward_kinematics' 11, '19 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [1:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.00x' at graph 1.01, first 1 left font ',8'
set label 3 '1.00x' at graph 1.01, first 2 left font ',8'
set label 4 '1.00x' at graph 1.01, first 3 left font ',8'
set label 5 '1.00x' at graph 1.01, first 4 left font ',8'
set label 6 '1.00x' at graph 1.01, first 5 left font ',8'
set label 7 '1.00x' at graph 1.01, first 6 left font ',8'
set label 8 '1.00x' at graph 1.01, first 7 left font ',8'
set label 9 '1.00x' at graph 1.01, first 8 left font ',8'
set label 10 '1.00x' at graph 1.01, first 9 left font ',8'
set label 11 '1.00x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 1
plot 'kernels.dat' index 2 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 2 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'h200, seeds large: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'ik:world_collision' 1, 'trajopt:self_collision' 2, 'trajopt:lbfgs_direction' 3, 'trajopt:forward_kinematics' 4, 'ik:self_collision' 5, 'ik:forward_kinematics' 6, 'trajopt:backward_kinematics' 7, 'trajopt:gradient_sum' 8, 'ik:backward_kinematics' 9, 'ik:gradient_sum' 10, 'ik:lbfgs_direction' 11, '12 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [0.1:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.00x' at graph 1.01, first 1 left font ',8'
set label 3 '1.01x' at graph 1.01, first 2 left font ',8'
set label 4 '1.00x' at graph 1.01, first 3 left font ',8'
set label 5 '1.01x' at graph 1.01, first 4 left font ',8'
set label 6 '1.00x' at graph 1.01, first 5 left font ',8'
set label 7 '1.00x' at graph 1.01, first 6 left font ',8'
set label 8 '1.00x' at graph 1.01, first 7 left font ',8'
set label 9 '1.02x' at graph 1.01, first 8 left font ',8'
set label 10 '1.00x' at graph 1.01, first 9 left font ',8'
set label 11 '1.01x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 0.1
plot 'kernels.dat' index 3 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 3 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'jetson_agx_orin_15w, seeds default: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'trajopt:self_collision' 1, 'ik:world_collision' 2, 'trajopt:forward_kinematics' 3, 'trajopt:gradient_sum' 4, 'trajopt:backward_kinematics' 5, 'ik:self_collision' 6, 'trajopt:lbfgs_direction' 7, 'ik:forward_kinematics' 8, 'ik:backward_kinematics' 9, 'ik:gradient_sum' 10, 'trajopt:smoothness' 11, '19 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [10:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.00x' at graph 1.01, first 1 left font ',8'
set label 3 '1.00x' at graph 1.01, first 2 left font ',8'
set label 4 '1.00x' at graph 1.01, first 3 left font ',8'
set label 5 '1.00x' at graph 1.01, first 4 left font ',8'
set label 6 '1.00x' at graph 1.01, first 5 left font ',8'
set label 7 '1.00x' at graph 1.01, first 6 left font ',8'
set label 8 '1.00x' at graph 1.01, first 7 left font ',8'
set label 9 '1.00x' at graph 1.01, first 8 left font ',8'
set label 10 '1.00x' at graph 1.01, first 9 left font ',8'
set label 11 '1.00x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 10
plot 'kernels.dat' index 4 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 4 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'jetson_agx_orin_15w, seeds large: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'ik:world_collision' 1, 'trajopt:self_collision' 2, 'trajopt:forward_kinematics' 3, 'ik:self_collision' 4, 'ik:forward_kinematics' 5, 'trajopt:backward_kinematics' 6, 'trajopt:gradient_sum' 7, 'ik:backward_kinematics' 8, 'ik:gradient_sum' 9, 'trajopt:smoothness' 10, 'ik:candidate_reduce' 11, '12 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [10:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.00x' at graph 1.01, first 1 left font ',8'
set label 3 '1.00x' at graph 1.01, first 2 left font ',8'
set label 4 '1.00x' at graph 1.01, first 3 left font ',8'
set label 5 '1.00x' at graph 1.01, first 4 left font ',8'
set label 6 '1.00x' at graph 1.01, first 5 left font ',8'
set label 7 '1.00x' at graph 1.01, first 6 left font ',8'
set label 8 '1.00x' at graph 1.01, first 7 left font ',8'
set label 9 '1.00x' at graph 1.01, first 8 left font ',8'
set label 10 '1.01x' at graph 1.01, first 9 left font ',8'
set label 11 '1.00x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 10
plot 'kernels.dat' index 5 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 5 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'jetson_agx_orin_maxn, seeds default: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'trajopt:self_collision' 1, 'ik:world_collision' 2, 'trajopt:forward_kinematics' 3, 'trajopt:lbfgs_direction' 4, 'trajopt:gradient_sum' 5, 'ik:self_collision' 6, 'trajopt:backward_kinematics' 7, 'ik:forward_kinematics' 8, 'ik:gradient_sum' 9, 'ik:backward_kinematics' 10, 'trajopt:smoothness' 11, '19 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [10:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.02x' at graph 1.01, first 1 left font ',8'
set label 3 '1.01x' at graph 1.01, first 2 left font ',8'
set label 4 '1.01x' at graph 1.01, first 3 left font ',8'
set label 5 '1.00x' at graph 1.01, first 4 left font ',8'
set label 6 '1.08x' at graph 1.01, first 5 left font ',8'
set label 7 '1.03x' at graph 1.01, first 6 left font ',8'
set label 8 '1.00x' at graph 1.01, first 7 left font ',8'
set label 9 '1.03x' at graph 1.01, first 8 left font ',8'
set label 10 '1.12x' at graph 1.01, first 9 left font ',8'
set label 11 '1.00x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 10
plot 'kernels.dat' index 6 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 6 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'jetson_agx_orin_maxn, seeds large: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'ik:world_collision' 1, 'trajopt:self_collision' 2, 'trajopt:forward_kinematics' 3, 'ik:self_collision' 4, 'ik:forward_kinematics' 5, 'trajopt:backward_kinematics' 6, 'trajopt:gradient_sum' 7, 'ik:backward_kinematics' 8, 'ik:gradient_sum' 9, 'trajopt:lbfgs_direction' 10, 'trajopt:smoothness' 11, '12 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [1:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.01x' at graph 1.01, first 1 left font ',8'
set label 3 '1.02x' at graph 1.01, first 2 left font ',8'
set label 4 '1.01x' at graph 1.01, first 3 left font ',8'
set label 5 '1.02x' at graph 1.01, first 4 left font ',8'
set label 6 '1.01x' at graph 1.01, first 5 left font ',8'
set label 7 '1.03x' at graph 1.01, first 6 left font ',8'
set label 8 '1.11x' at graph 1.01, first 7 left font ',8'
set label 9 '1.05x' at graph 1.01, first 8 left font ',8'
set label 10 '1.13x' at graph 1.01, first 9 left font ',8'
set label 11 '1.00x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 1
plot 'kernels.dat' index 7 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 7 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'rtx_2080_ti, seeds default: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'trajopt:lbfgs_direction' 1, 'trajopt:self_collision' 2, 'ik:world_collision' 3, 'trajopt:forward_kinematics' 4, 'ik:self_collision' 5, 'trajopt:gradient_sum' 6, 'trajopt:smoothness' 7, 'trajopt:backward_kinematics' 8, 'ik:forward_kinematics' 9, 'ik:lbfgs_direction' 10, 'ik:backward_kinematics' 11, '19 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [1:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.00x' at graph 1.01, first 1 left font ',8'
set label 3 '1.02x' at graph 1.01, first 2 left font ',8'
set label 4 '1.00x' at graph 1.01, first 3 left font ',8'
set label 5 '1.02x' at graph 1.01, first 4 left font ',8'
set label 6 '1.01x' at graph 1.01, first 5 left font ',8'
set label 7 '1.06x' at graph 1.01, first 6 left font ',8'
set label 8 '1.00x' at graph 1.01, first 7 left font ',8'
set label 9 '1.00x' at graph 1.01, first 8 left font ',8'
set label 10 '1.02x' at graph 1.01, first 9 left font ',8'
set label 11 '1.00x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.01x' at graph 1.01, first 12 left font ',8'
base = 1
plot 'kernels.dat' index 8 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 8 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset label
set title 'rtx_2080_ti, seeds large: top 12 kernels (right: speedup of vapr_default)'
set ytics ('trajopt:swept_collision' 0, 'ik:world_collision' 1, 'trajopt:self_collision' 2, 'trajopt:forward_kinematics' 3, 'ik:self_collision' 4, 'ik:forward_kinematics' 5, 'trajopt:backward_kinematics' 6, 'trajopt:gradient_sum' 7, 'trajopt:lbfgs_direction' 8, 'ik:backward_kinematics' 9, 'ik:gradient_sum' 10, 'ik:candidate_reduce' 11, '12 other kernels' 12)
set yrange [12.6:-0.6]
set xrange [1:*]
set label 1 '1.00x' at graph 1.01, first 0 left font ',8'
set label 2 '1.01x' at graph 1.01, first 1 left font ',8'
set label 3 '1.02x' at graph 1.01, first 2 left font ',8'
set label 4 '1.01x' at graph 1.01, first 3 left font ',8'
set label 5 '1.02x' at graph 1.01, first 4 left font ',8'
set label 6 '1.01x' at graph 1.01, first 5 left font ',8'
set label 7 '1.05x' at graph 1.01, first 6 left font ',8'
set label 8 '1.12x' at graph 1.01, first 7 left font ',8'
set label 9 '1.00x' at graph 1.01, first 8 left font ',8'
set label 10 '1.04x' at graph 1.01, first 9 left font ',8'
set label 11 '1.13x' at graph 1.01, first 10 left font ',8'
set label 12 '1.00x' at graph 1.01, first 11 left font ',8'
set label 13 '1.00x' at graph 1.01, first 12 left font ',8'
base = 1
plot 'kernels.dat' index 9 using (base):($1-0.4+bar*0.5):(base):3:($1-0.4):($1-0.4+bar) with boxxyerror title 'FP32', '' index 9 using (base):($1-0.4+bar*1.5):(base):4:($1-0.4+bar*1):($1-0.4+bar*2) with boxxyerror title 'vapr_default'
unset multiplot
