# vapr search: box_panda_flipped, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 33 bits, traffic reduction 78.6%
schema: vapr.precision/1
name: search-box_panda_flipped
tensors:
  out_spheres: E3M6   # E3M6
  grad_out_spheres: E4M1   # E4M1
  out_vec: e2m1fn   # E2M1
  closest_pt: E3M1   # E3M1
  closest_pt_swept: e5m2   # E5M2
