// Where vapr finds its data: the Panda (URDF, spheres), the MotionBenchMaker problems and the
// cell libraries, all in the repository's data/ with their licences (data/README.md).
#pragma once

#include <filesystem>

namespace vapr {

/// $VAPR_DATA_DIR when set and non-empty, else data/ of the source tree this binary was built
/// from. Does not check that it exists (the readers name a missing file).
std::filesystem::path data_dir();

}  // namespace vapr
