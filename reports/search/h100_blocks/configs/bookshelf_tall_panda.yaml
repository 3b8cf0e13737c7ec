# vapr search: bookshelf_tall_panda, fewest bits with no success drop (20/20 as FP32, 20 problems, cuda on cuda:NVIDIA H100 80GB HBM3), 55 bits, traffic reduction 61.0%
schema: vapr.precision/1
name: search-bookshelf_tall_panda
tensors:
  out_spheres: fp32   # E8M23
  grad_out_spheres: E3M4   # E3M4
  out_vec: e2m1fn   # E2M1
  closest_pt: e3m2fn   # E3M2
  closest_pt_swept: E3M1   # E3M1
