# vapr search: cage_panda, fewest bits with no success drop (20/19 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 40 bits, traffic reduction 74.2%
schema: vapr.precision/1
name: search-cage_panda
tensors:
  out_spheres: E2M7   # E2M7
  grad_out_spheres: e4m3fn   # E4M3
  out_vec: e2m3fn   # E2M3
  closest_pt: e4m3fn   # E4M3
  closest_pt_swept: e5m2   # E5M2
