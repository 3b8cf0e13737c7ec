# All five tensors in E4M3 (OCP FP8, saturating): the planner's native FP8 storage
# (`vapr plan-bench --precision e4m3`). An upper bound on the traffic saving of FP8, not a
# configuration expected to plan as well as FP32 (positions lose to 4 significant bits).
# Schema vapr.precision/1.
schema: vapr.precision/1
name: fp8_e4m3_all
tensors:
  out_spheres: e4m3fn
  grad_out_spheres: e4m3fn
  out_vec: e4m3fn
  closest_pt: e4m3fn
  closest_pt_swept: e4m3fn
