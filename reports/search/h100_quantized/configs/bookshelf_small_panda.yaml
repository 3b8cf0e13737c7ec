# vapr search: bookshelf_small_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 37 bits, traffic reduction 75.6%
schema: vapr.precision/1
name: search-bookshelf_small_panda
tensors:
  out_spheres: E2M7   # E2M7
  grad_out_spheres: e4m3fn   # E4M3
  out_vec: e2m1fn   # E2M1
  closest_pt: E5M4   # E5M4
  closest_pt_swept: E3M1   # E3M1
