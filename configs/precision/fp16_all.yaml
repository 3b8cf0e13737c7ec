# All five tensors in FP16: the planner's native half storage (`vapr plan-bench --precision
# fp16`), so a prediction with it can be set against a measured FP16 run. Schema vapr.precision/1.
schema: vapr.precision/1
name: fp16_all
tensors:
  out_spheres: fp16
  grad_out_spheres: fp16
  out_vec: fp16
  closest_pt: fp16
  closest_pt_swept: fp16
