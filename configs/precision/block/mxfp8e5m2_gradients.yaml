# The shipped configuration (vapr_default.yaml) with its four gradient tensors stored as OCP
# MXFP8 E5M2 instead of plain E5M2: the same elements, 32 a block sharing one E8M0 scale
# (8.25 bits a value). What the traffic model charges for the scales; the planner runs it (a
# block pass after each producer: planner/README.md).
schema: vapr.precision/1
name: mxfp8e5m2_gradients
tensors:
  out_spheres: fp16
  grad_out_spheres: mxfp8e5m2
  out_vec: mxfp8e5m2
  closest_pt: mxfp8e5m2
  closest_pt_swept: mxfp8e5m2
