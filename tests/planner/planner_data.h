// The Panda and the MotionBenchMaker set from data/ (or $VAPR_DATA_DIR), each loaded
// once, for every planner test.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "vapr/planner/robot.h"
#include "vapr/planner/world.h"
#include "vapr/core/data_dir.h"

namespace vapr::planner::test {

inline const Robot& panda() {
  static const Robot robot = load_default_robot();
  return robot;
}

inline const std::vector<MbmProblem>& mbm() {
  static const std::vector<MbmProblem> problems = load_mbm(vapr::data_dir() / "mbm" / "mb_set.json");
  return problems;
}

inline const MbmProblem& problem(const std::string& set, int index) {
  for (const MbmProblem& p : mbm())
    if (p.set == set && p.index == index) return p;
  throw std::runtime_error("no problem " + set);
}

}  // namespace vapr::planner::test
