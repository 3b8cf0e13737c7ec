# vapr_default.yaml with its four gradient tensors stored as OCP MXFP4 (E2M1 elements, 32 a
# block sharing one E8M0 scale: 4.25 bits a value). A block scale is what lets 3 bits of
# element range cover gradients that span decades; the traffic model prices it and the planner
# runs it (a block pass after each producer: planner/README.md).
schema: vapr.precision/1
name: mxfp4_gradients
tensors:
  out_spheres: fp16
  grad_out_spheres: mxfp4
  out_vec: mxfp4
  closest_pt: mxfp4
  closest_pt_swept: mxfp4
