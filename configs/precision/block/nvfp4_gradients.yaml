# vapr_default.yaml with its four gradient tensors stored as NVFP4: E2M1 elements, 16 a block
# sharing an FP8 E4M3 scale, and one FP32 scale per tensor (4.5 bits a value). NVIDIA's format,
# not OCP's; the scale rule vapr implements is in core/include/vapr/core/block_convert.h. The
# planner takes the tensor scale over each batch slice of the tensor (planner/README.md).
schema: vapr.precision/1
name: nvfp4_gradients
tensors:
  out_spheres: fp16
  grad_out_spheres: nvfp4
  out_vec: nvfp4
  closest_pt: nvfp4
  closest_pt_swept: nvfp4
