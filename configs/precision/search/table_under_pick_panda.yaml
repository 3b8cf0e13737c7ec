# vapr search: table_under_pick_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 24 bits, traffic reduction 84.4%
schema: vapr.precision/1
name: search-table_under_pick_panda
tensors:
  out_spheres: E3M4   # E3M4
  grad_out_spheres: e2m1fn   # E2M1
  out_vec: e2m1fn   # E2M1
  closest_pt: e2m1fn   # E2M1
  closest_pt_swept: e2m1fn   # E2M1
