# vapr search: table_pick_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 34 bits, traffic reduction 78.0%
schema: vapr.precision/1
name: search-table_pick_panda
tensors:
  out_spheres: E3M4   # E3M4
  grad_out_spheres: e2m1fn   # E2M1
  out_vec: E4M5   # E4M5
  closest_pt: e4m3fn   # E4M3
  closest_pt_swept: e2m1fn   # E2M1
