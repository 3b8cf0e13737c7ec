# All five tensors in E5M2 (OCP FP8, saturating): the planner's native FP8 storage
# (`vapr plan-bench --precision e5m2`); same traffic as fp8_e4m3_all, more range, fewer digits.
# Schema vapr.precision/1.
schema: vapr.precision/1
name: fp8_e5m2_all
tensors:
  out_spheres: e5m2
  grad_out_spheres: e5m2
  out_vec: e5m2
  closest_pt: e5m2
  closest_pt_swept: e5m2
