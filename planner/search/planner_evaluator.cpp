// Planner-backed evaluation of configurations with a pool of workers (planner_evaluator.h).
#include "vapr/planner/search/planner_evaluator.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "vapr/planner/motion/plan_bench.h"
#include "vapr/core/error.h"

namespace vapr::planner::search {

namespace {

/// A MotionBackend that forwards everything to another one but keeps released buffers for
/// reuse (same size, zero-filled again on the backend's stream): a fresh planner per problem
/// then costs no cudaMalloc/cudaFree, whose implicit device synchronisation would serialise
/// the workers.
class RecyclingBackend final : public motion::MotionBackend {
 public:
  explicit RecyclingBackend(std::unique_ptr<motion::MotionBackend> inner) : inner_(std::move(inner)) {}
  ~RecyclingBackend() override {
    for (auto& [bytes, list] : free_)
      for (void* p : list) inner_->release(p);
  }

  std::string name() const override { return inner_->name(); }
  bool is_device() const override { return inner_->is_device(); }
  void bind_thread() override { inner_->bind_thread(); }
  void* allocate(size_t bytes) override {
    auto it = free_.find(bytes);
    if (it != free_.end() && !it->second.empty()) {
      void* p = it->second.back();
      it->second.pop_back();
      inner_->fill_zero(p, bytes);
      size_of_[p] = bytes;
      return p;
    }
    void* p = inner_->allocate(bytes);
    size_of_[p] = bytes;
    return p;
  }
  void release(void* ptr) override {
    const auto it = size_of_.find(ptr);
    if (it == size_of_.end()) return inner_->release(ptr);
    free_[it->second].push_back(ptr);
    size_of_.erase(it);
  }
  void upload(void* dst, const void* src, size_t bytes) override { inner_->upload(dst, src, bytes); }
  void download(void* dst, const void* src, size_t bytes) override { inner_->download(dst, src, bytes); }
  void fill_zero(void* dst, size_t bytes) override { inner_->fill_zero(dst, bytes); }
  void copy(void* dst, const void* src, size_t bytes) override { inner_->copy(dst, src, bytes); }
  void synchronize() override { inner_->synchronize(); }
  uint64_t count_nonzero(const void* data, uint64_t values, int bytes_per_value) override {
    return inner_->count_nonzero(data, values, bytes_per_value);
  }
  void fake_quantize(const uint32_t* in, uint32_t* out, size_t count, const core::FpFormat& format) override {
    inner_->fake_quantize(in, out, count, format);
  }
  void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses) override {
    inner_->forward_kinematics(ctx, q, poses);
  }
  void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    inner_->world_collision(ctx, world, p);
  }
  void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    inner_->swept_collision(ctx, world, p);
  }
  void self_collision(const KernelContext& ctx, const SelfCollisionParams& p) override {
    inner_->self_collision(ctx, p);
  }
  void gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost) override {
    inner_->gradient_sum(ctx, world, sphere_cost);
  }
  void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost,
                 float* grad) override {
    inner_->pose_cost(ctx, poses, p, cost, grad);
  }
  void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q) override {
    inner_->limit_cost(ctx, q, p, cost, grad_q);
  }
  void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                           bool accumulate) override {
    inner_->backward_kinematics(ctx, poses, pose_grad, grad_q, accumulate);
  }
  void lbfgs_direction(const motion::LbfgsView& v, const motion::LineSearch& ls) override {
    inner_->lbfgs_direction(v, ls);
  }
  void lbfgs_candidates(const motion::LbfgsView& v, const motion::LineSearch& ls, float* q) override {
    inner_->lbfgs_candidates(v, ls, q);
  }
  void smoothness(const motion::SmoothnessParams& sp, int candidates, const float* q, float* grad,
                  float* cost) override {
    inner_->smoothness(sp, candidates, q, grad, cost);
  }
  void candidate_reduce(const motion::LbfgsView& v, const motion::LineSearch& ls, const motion::CandidateView& cv,
                        const motion::ReduceInputs& in) override {
    inner_->candidate_reduce(v, ls, cv, in);
  }
  void line_search_select(const motion::LbfgsView& v, const motion::LineSearch& ls, const motion::CandidateView& cv,
                          bool first) override {
    inner_->line_search_select(v, ls, cv, first);
  }
  motion::Profiler& profiler() override { return inner_->profiler(); }

 private:
  std::unique_ptr<motion::MotionBackend> inner_;
  std::map<size_t, std::vector<void*>> free_;
  std::map<void*, size_t> size_of_;
};

}  // namespace

class PlannerEvaluator::Worker {
 public:
  Worker(const std::string& backend, int host_rank) : backend_(motion::make_motion_backend(backend, host_rank)) {}
  motion::MotionBackend& backend() { return backend_; }

 private:
  RecyclingBackend backend_;
};

Evaluation combine_outcomes(const std::vector<PlanOutcome>& per_problem) {
  Evaluation e;
  e.problems = static_cast<int>(per_problem.size());
  for (const PlanOutcome& o : per_problem) {
    e.successes += o.success ? 1 : 0;
    e.seconds += o.seconds;
    e.work_us += o.work_us;
  }
  return e;
}

PlannerEvaluator::PlannerEvaluator(const Robot& robot, const motion::Validator& validator,
                                   std::vector<const MbmProblem*> problems, const PlannerEvaluatorOptions& options)
    : robot_(robot), validator_(validator), options_(options) {
  if (options.workers < 1) throw ConfigError(fmt::format("--workers {}: at least 1 is needed", options.workers));
  for (const MbmProblem* p : problems)
    problems_.push_back(p);  // marked problems too (world.h: every problem is planned)
  if (problems_.empty()) throw ConfigError("search: no problem to evaluate");
  for (int k = 0; k < options.workers; ++k)
    workers_.push_back(std::make_unique<Worker>(options.backend, options.host_rank));
}

PlannerEvaluator::~PlannerEvaluator() = default;

std::string PlannerEvaluator::device() const { return workers_.front()->backend().name(); }

void PlannerEvaluator::plan(const std::vector<PlanItem>& items,
                            const std::function<void(size_t, const PlanOutcome&)>& done, const StopRequested& stop) {
  for (const PlanItem& item : items)
    if (item.problem < 0 || item.problem >= problems())
      throw ConfigError(
          fmt::format("search: problem {} of an evaluation is outside the {} of the subset", item.problem, problems()));
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex report_mutex;
  std::exception_ptr error;

  auto work = [&](Worker& worker) {
    try {
      worker.backend().bind_thread();
      for (;;) {
        if (failed || (stop && stop())) return;
        const size_t i = next++;
        if (i >= items.size()) return;
        const PlanItem& item = items[i];
        motion::PlannerOptions po = options_.planner;
        po.precision = genome_config(item.genome, genome_key(item.genome));
        po.storage = StorageMode::kFakeQuant;
        po.check_buffer = static_cast<float>(options_.sphere_buffer);
        po.kernel_timing = false;
        const auto t0 = std::chrono::steady_clock::now();
        motion::MotionPlanner planner(worker.backend(), robot_, po);
        motion::PlanResult result;
        const motion::ProblemRecord r = motion::plan_and_validate(
            planner, validator_, *problems_[static_cast<size_t>(item.problem)], options_.sphere_buffer, &result);
        PlanOutcome outcome;
        outcome.success = r.success;
        outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        outcome.work_us = options_.work_weights ? options_.work_weights->work_us(result.profile) : 0.0;
        std::lock_guard<std::mutex> lock(report_mutex);
        done(i, outcome);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(report_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };

  if (workers_.size() == 1) {
    work(*workers_.front());
  } else {
    std::vector<std::thread> threads;
    for (auto& w : workers_) threads.emplace_back(work, std::ref(*w));
    for (std::thread& t : threads) t.join();
  }
  if (error) std::rethrow_exception(error);
}

void PlannerEvaluator::evaluate(const std::vector<Genome>& batch, const EvaluationDone& done,
                                const StopRequested& stop) {
  const size_t per_config = problems_.size();
  std::vector<PlanItem> items;  // configuration-major: a configuration's problems are together
  for (const Genome& g : batch)
    for (size_t p = 0; p < per_config; ++p) items.push_back(PlanItem{g, static_cast<int>(p)});
  std::vector<std::vector<PlanOutcome>> outcomes(batch.size(), std::vector<PlanOutcome>(per_config));
  std::vector<size_t> remaining(batch.size(), per_config);
  plan(
      items,
      [&](size_t i, const PlanOutcome& outcome) {  // serialised by plan()
        const size_t c = i / per_config;
        outcomes[c][i % per_config] = outcome;
        if (--remaining[c] == 0) done(c, combine_outcomes(outcomes[c]));
      },
      stop);
}

}  // namespace vapr::planner::search
