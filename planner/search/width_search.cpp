// Phase 1: binary search (or scan) over the catalog's widths per tensor (width_search.h).
#include "vapr/planner/search/width_search.h"

#include <algorithm>
#include <functional>

namespace vapr::planner::search {

namespace {

/// The binary search of one tensor over indices [lo, hi) of catalog_widths(); hi is known to pass.
struct Bisection {
  int lo = 0, hi = 0;
  bool done() const { return lo >= hi; }
  int probe() const { return (lo + hi) / 2; }
};

}  // namespace

int width_search_evaluations_at_most(bool scan, bool blocks) {
  const std::vector<int>& widths = catalog_widths();
  const int fp32_width = static_cast<int>(widths.size()) - 1;
  auto splits = [&](int w) { return static_cast<int>(formats_of_width(widths[w]).size()); };
  // The costliest bisection path over [lo, hi): the probe's splits, then the dearer side.
  std::function<int(Bisection)> costliest = [&](Bisection b) {
    if (b.done()) return 0;
    const int p = b.probe();
    return splits(p) + std::max(costliest({b.lo, p}), costliest({p + 1, b.hi}));
  };
  int per_tensor = 0;
  if (scan)
    for (int w = 0; w < fp32_width; ++w) per_tensor += splits(w);
  else
    per_tensor = costliest({0, fp32_width});
  if (blocks) per_tensor += static_cast<int>(block_format_indices().size());
  return per_tensor * static_cast<int>(core::kTensorCount);
}

WidthSearchResult search_widths(CachedEvaluator& evaluator, const Requirement& baseline, bool scan, bool blocks) {
  const std::vector<int>& widths = catalog_widths();
  const int fp32_width = static_cast<int>(widths.size()) - 1;  // 32: FP32, passes by definition
  WidthSearchResult result;
  std::array<Bisection, core::kTensorCount> search;
  std::array<std::vector<int>, core::kTensorCount> scan_left;  // width indices still to probe (scan)
  for (size_t t = 0; t < core::kTensorCount; ++t) {
    result.tensors[t].tensor = static_cast<core::Tensor>(t);
    search[t] = {0, fp32_width};
    for (int w = 0; w < fp32_width; ++w) scan_left[t].push_back(w);
  }
  auto active = [&](size_t t) { return scan ? !scan_left[t].empty() : !search[t].done(); };

  for (;;) {
    // One round: every unfinished tensor's next width, each split of it, in one batch.
    std::vector<Genome> batch;
    std::array<int, core::kTensorCount> probe_index{};
    for (size_t t = 0; t < core::kTensorCount; ++t) {
      if (!active(t)) continue;
      probe_index[t] = scan ? scan_left[t].front() : search[t].probe();
      for (int f : formats_of_width(widths[probe_index[t]]))
        batch.push_back(single_tensor_genome(static_cast<core::Tensor>(t), f));
    }
    if (batch.empty()) break;
    const std::vector<Evaluation> results = evaluator.evaluate(batch);
    size_t next = 0;
    for (size_t t = 0; t < core::kTensorCount; ++t) {
      if (!active(t)) continue;
      WidthProbe probe;
      probe.width = widths[probe_index[t]];
      // The best split: the most successes among those within the work constraint, else overall.
      bool best_ok = false;
      for (int f : formats_of_width(probe.width)) {
        const Evaluation& e = results[next++];
        probe.splits.push_back({f, e});
        const bool ok = baseline.work_ok(e);
        if (probe.best_split < 0 || (ok && !best_ok) || (ok == best_ok && e.successes > probe.best_successes)) {
          probe.best_successes = e.successes;
          probe.best_split = f;
          best_ok = ok;
        }
      }
      probe.passed = best_ok && probe.best_successes >= baseline.successes;
      if (scan) {
        scan_left[t].erase(scan_left[t].begin());
      } else if (probe.passed) {
        search[t].hi = probe_index[t];
      } else {
        search[t].lo = probe_index[t] + 1;
      }
      result.tensors[t].probes.push_back(probe);
    }
  }

  for (TensorWidth& tw : result.tensors) {
    std::sort(tw.probes.begin(), tw.probes.end(),
              [](const WidthProbe& a, const WidthProbe& b) { return a.width < b.width; });
    tw.width = widths[fp32_width];
    tw.format = fp32_index();
    for (const WidthProbe& p : tw.probes)
      if (p.passed) {
        tw.width = p.width;
        tw.format = p.best_split;
        break;
      }
    int best_narrower = -1;
    for (const WidthProbe& p : tw.probes) {
      if (p.best_successes < best_narrower) tw.non_monotonic.push_back(p.width);
      best_narrower = std::max(best_narrower, p.best_successes);
    }
  }
  if (!blocks) return result;

  // Every block format on every tensor, one batch.
  std::vector<Genome> batch;
  for (size_t t = 0; t < core::kTensorCount; ++t)
    for (int f : block_format_indices()) batch.push_back(single_tensor_genome(static_cast<core::Tensor>(t), f));
  const std::vector<Evaluation> results = evaluator.evaluate(batch);
  size_t next = 0;
  for (TensorWidth& tw : result.tensors)
    for (int f : block_format_indices()) {
      BlockProbe probe{f, format_bits(f), results[next++], false};
      probe.passed = baseline.work_ok(probe.evaluation) && probe.evaluation.successes >= baseline.successes;
      if (probe.passed && probe.bits < tw.width &&
          (tw.block_beats_plain < 0 || probe.bits < format_bits(tw.block_beats_plain)))
        tw.block_beats_plain = f;
      tw.blocks.push_back(probe);
    }
  return result;
}

}  // namespace vapr::planner::search
