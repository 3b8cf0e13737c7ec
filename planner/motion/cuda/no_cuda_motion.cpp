// Without CUDA: the CUDA motion backend cannot be made.
#include "vapr/planner/motion/motion_backend.h"
#include "vapr/core/error.h"

namespace vapr::planner::motion {

std::unique_ptr<MotionBackend> make_cuda_motion_backend(int) {
  throw vapr::Error("this vapr was built without CUDA: the cuda backend is unavailable");
}

}  // namespace vapr::planner::motion
