# The shipped VaPr configuration: what `vapr simulate` predicts when given no --precision.
# Schema vapr.precision/1 (core/include/vapr/core/precision_config.h).
#
# out_spheres holds sphere centres and radii in metres, the input of every collision check:
# distances need about a millimetre over a workspace of about a metre. FP16 keeps 11
# significant bits (steps of 0.5 to 1 mm near 1 m); an FP8 format keeps 3 or 4 (steps of 6 to
# 25 cm near 1 m), so positions stay FP16 (no value comes near FP16's 65504, so overflow to Inf cannot happen).
#
# The four gradient tensors (grad_out_spheres, out_vec, and the gradient+cost rows of
# closest_pt and closest_pt_swept) want range more than precision: they are cost weights
# (50..5000) times distances and derivatives spanning mm to m, so their magnitudes spread over
# many decades; most values are exactly zero (which every format keeps); and L-BFGS needs
# their direction, not their last digits. e5m2 covers 1.5e-5 (subnormal) .. 57344, e4m3fn only
# 2e-3 .. 448, so e5m2 flushes small gradients and saturates large ones far less often. It is
# also a format Hopper converts natively (F2FP E5M2), so the SM placement has a real baseline.
schema: vapr.precision/1
name: vapr_default
tensors:
  out_spheres: fp16
  grad_out_spheres: e5m2
  out_vec: e5m2
  closest_pt: e5m2
  closest_pt_swept: e5m2
