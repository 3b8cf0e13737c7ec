# vapr search: table_pick_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 22 bits, traffic reduction 85.6%
schema: vapr.precision/1
name: search-table_pick_panda
tensors:
  out_spheres: e3m2fn   # E3M2
  grad_out_spheres: e2m1fn   # E2M1
  out_vec: e2m1fn   # E2M1
  closest_pt: e2m1fn   # E2M1
  closest_pt_swept: e2m1fn   # E2M1
