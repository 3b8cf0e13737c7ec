# vapr search: box_panda_flipped, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 44 bits, traffic reduction 70.8%
schema: vapr.precision/1
name: search-box_panda_flipped
tensors:
  out_spheres: E3M6   # E3M6
  grad_out_spheres: E7M2   # E7M2
  out_vec: E2M5   # E2M5
  closest_pt: e3m2fn   # E3M2
  closest_pt_swept: E8M1   # E8M1
