# vapr search: box_panda, fewest bits with no success drop (16/14 as FP32, 20 problems, cuda on cuda:NVIDIA H200), 32 bits, traffic reduction 80.6%
schema: vapr.precision/1
name: search-box_panda
tensors:
  out_spheres: e3m2fn   # E3M2
  grad_out_spheres: e2m1fn   # E2M1
  out_vec: e2m3fn   # E2M3
  closest_pt: e4m3fn   # E4M3
  closest_pt_swept: E3M4   # E3M4
