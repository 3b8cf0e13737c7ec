# vapr search: box_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 37 bits, traffic reduction 76.2%
schema: vapr.precision/1
name: search-box_panda
tensors:
  out_spheres: E3M6   # E3M6
  grad_out_spheres: E3M1   # E3M1
  out_vec: e2m3fn   # E2M3
  closest_pt: e4m3fn   # E4M3
  closest_pt_swept: E3M4   # E3M4
