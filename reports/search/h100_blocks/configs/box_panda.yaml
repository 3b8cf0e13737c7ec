# vapr search: box_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 35 bits, traffic reduction 76.4%
schema: vapr.precision/1
name: search-box_panda
tensors:
  out_spheres: E5M10   # E5M10
  grad_out_spheres: E3M1   # E3M1
  out_vec: e2m1fn   # E2M1
  closest_pt: e2m1fn   # E2M1
  closest_pt_swept: e3m2fn   # E3M2
