# vapr search: bookshelf_tall_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 34 bits, traffic reduction 77.7%
schema: vapr.precision/1
name: search-bookshelf_tall_panda
tensors:
  out_spheres: E2M7   # E2M7
  grad_out_spheres: E3M1   # E3M1
  out_vec: e2m1fn   # E2M1
  closest_pt: E7M2   # E7M2
  closest_pt_swept: E3M1   # E3M1
