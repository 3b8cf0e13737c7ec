# vapr search: table_under_pick_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 34 bits, traffic reduction 78.0%
schema: vapr.precision/1
name: search-table_under_pick_panda
tensors:
  out_spheres: E2M7   # E2M7
  grad_out_spheres: e4m3fn   # E4M3
  out_vec: e2m1fn   # E2M1
  closest_pt: e4m3fn   # E4M3
  closest_pt_swept: e2m1fn   # E2M1
