# vapr search: cage_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 28 bits, traffic reduction 80.8%
schema: vapr.precision/1
name: search-cage_panda
tensors:
  out_spheres: E3M6   # E3M6
  grad_out_spheres: E3M1   # E3M1
  out_vec: e2m1fn   # E2M1
  closest_pt: E2M2   # E2M2
  closest_pt_swept: e2m1fn   # E2M1
