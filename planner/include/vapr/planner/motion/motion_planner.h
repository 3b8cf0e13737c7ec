// Motion generation for one MotionBenchMaker-style problem: IK over many seeds, trajectory
// optimisation over seeds x H waypoints from the start to IK solutions (seeded by straight
// lines, via the retract configuration and, when those fail, by a sampled joint-space graph),
// attempts with fresh seeds, phase and kernel timing.
//
// Every optimisation runs on the MotionBackend with buffers allocated once (per planner) and
// no host synchronisation inside the L-BFGS iterations; the host syncs once per phase to read
// the results. The precision configuration applies to every read of the five tensors, the
// planner's own feasibility checks (IK acceptance, the fine trajectory check, graph edges)
// included, as a GPU that stored them narrow would (DESIGN.md "Policies"). The old behaviour,
// checks in FP32 (`check_precision` false, `--checks fp32`), stays as a named option: it lets a
// narrow format lower only the optimiser's quality. The independent validator (validator.h)
// stays FP32 with the full geometry and judges success in the end.
//
// Trajectory timing: the optimiser works in units of one step; the time step is then the
// smallest dt at which the rest-to-rest trajectory (padded as smoothness.h) meets the
// velocity, acceleration and jerk limits: dt = max(|D1|/v_max, sqrt(|D2|/a_max),
// cbrt(|D3|/j_max)) over joints and steps, floored at min_dt.
#pragma once

#include <cstdint>
#include <memory>
#include <limits>
#include <string>
#include <vector>

#include "vapr/planner/motion/lbfgs_solver.h"
#include "vapr/planner/precision_plan.h"
#include "vapr/planner/robot.h"
#include "vapr/planner/workspace.h"
#include "vapr/planner/world.h"

namespace vapr::planner::motion {

struct PlannerOptions {
  int ik_seeds = 100;
  int to_seeds = 2;
  int ik_iterations = 100;
  int to_iterations = 100;
  int max_attempts = 4;
  int horizon = 32;
  int ik_solutions_for_to = 4;  ///< distinct IK goals the TO seeds are spread over
  uint64_t seed = 1;            ///< key of the random streams (seeds of every attempt)
  // Costs.
  float opt_buffer = 0.01f;                         ///< sphere buffer in the optimisers (m), a margin over check_buffer
  float check_buffer = 0.0f;                        ///< sphere buffer of the feasibility checks (m)
  float activation = 0.02f;                         ///< trajectory optimisation's collision activation distance (m)
  float ik_buffer = 0.002f, ik_activation = 0.01f;  ///< IK's: goals often sit close to obstacles
  float ik_collision_weight = 50.f, to_collision_weight = 50.f;
  float self_weight = 50.f;
  float pos_weight = 5000.f, rot_weight = 500.f;
  float limit_weight = 100.f, limit_margin = 0.01f;
  float w_vel = 1.f, w_acc = 20.f, w_jerk = 20.f;
  int sweep_steps = 4;
  LbfgsOptions ik_lbfgs, to_lbfgs;
  // Success.
  double position_tolerance = 0.005, rotation_tolerance = 0.05;
  double interpolation_step = 0.01;  ///< rad of joint motion between checked configurations
  double min_dt = 0.01;
  // Geometric planner.
  bool geometric = true;
  int graph_samples = 400;
  int graph_neighbours = 8;
  double edge_step = 0.05;  ///< rad between checked configurations on a graph edge
  // Precision.
  core::PrecisionConfig precision;
  StorageMode storage = StorageMode::kFakeQuant;
  bool check_precision = true;  ///< apply the precision to the feasibility checks too (false: FP32 checks)
  bool kernel_timing = true;    ///< events around every kernel call (off: phases only)
  bool grasp_rule = true;       ///< leave the grasp target out of the planning world
  GraspRule grasp;

  PlannerOptions();
};

/// What IK's candidates did, summed over a plan's attempts: tells a seed or convergence
/// problem (no candidate reaches the pose) from an acceptance problem (candidates reach it but
/// collide or leave the limits).
struct IkDiagnosis {
  int candidates = 0;  ///< seeds optimised
  int free = 0;        ///< passed the FP32 collision and limit check
  int pose_ok = 0;     ///< within 0.8 x the pose tolerances (collision not considered)
  int accepted = 0;    ///< both
  double best_position_error = std::numeric_limits<double>::infinity();       ///< m, any candidate
  double best_rotation_error = std::numeric_limits<double>::infinity();       ///< rad, same candidate
  double best_free_position_error = std::numeric_limits<double>::infinity();  ///< m, free candidates only
};

struct PlanResult {
  bool success = false;  ///< the planner's own checks passed
  int attempts = 0;
  std::string seed_kind;                        ///< "straight", "retract", "graph" or "" (none)
  std::vector<std::vector<double>> trajectory;  ///< H waypoints (rad)
  double dt = 0;                                ///< s per step
  double motion_time = 0;                       ///< (H - 1) dt
  double path_length = 0;                       ///< sum over steps of |q_{h+1} - q_h| (rad)
  double planning_ms = 0;                       ///< wall time of plan(), host clock, synchronised
  int ik_solutions = 0;                         ///< IK seeds accepted in the last attempt
  IkDiagnosis ik;                               ///< over all attempts
  Profile profile;                              ///< per phase: time, kernel times and call counts
};

class MotionPlanner {
 public:
  MotionPlanner(MotionBackend& backend, const Robot& robot, const PlannerOptions& options);
  ~MotionPlanner();

  PlanResult plan(const MbmProblem& problem);
  /// Seeds for the next plans, at most the constructor's options (the buffers' sizes).
  void set_seeds(int ik_seeds, int to_seeds);
  /// Runs one small plan so that one-time costs (context, first launches, allocations) are
  /// paid; returns its wall time (ms), which the benchmark reports apart.
  double warm_up(const MbmProblem& problem);

  const PlannerOptions& options() const { return options_; }

  // Building blocks (public for tests).
  /// IK: accepted solutions (each dof values) sorted by joint distance from `start`.
  std::vector<std::vector<float>> solve_ik(const Transform& goal, const std::vector<float>& start, int attempt,
                                           IkDiagnosis* diagnosis);
  /// Per configuration ([count, dof]): 1 when collision-free and within limits (checks' buffer).
  std::vector<uint8_t> check_configs(const std::vector<float>& configs);
  /// Linear interpolation of a trajectory at options().interpolation_step.
  std::vector<float> interpolate(const std::vector<float>& traj, int waypoints, double step) const;
  /// The smallest feasible time step of a trajectory [H, dof].
  double time_step(const std::vector<float>& traj) const;
  /// Optimises the given seed trajectories ([seeds, H, dof]); returns the optimised ones.
  std::vector<float> optimise_trajectories(const std::vector<float>& seeds, int count);
  /// A joint-space path from start to one of the goals through a sampled graph (empty if none).
  std::vector<std::vector<float>> graph_path(const std::vector<float>& start,
                                             const std::vector<std::vector<float>>& goals, int attempt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  MotionBackend& backend_;
  const Robot& robot_;
  PlannerOptions options_;
};

/// Seeds per the benchmark's settings: "default" (100 IK / 2 TO, or 400 / 20 for cage_panda,
/// table_pick_panda, table_under_pick_panda) or "large" (2000 / 100); throws ConfigError.
void apply_seed_setting(const std::string& setting, const std::string& set, PlannerOptions* options);

}  // namespace vapr::planner::motion
