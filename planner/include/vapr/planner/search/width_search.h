// Phase 1 of the format search: per tensor, the narrowest catalog width that keeps the
// environment's FP32 success, the other four tensors in FP32.
//
// A width passes when any of its catalog splits (E2M5 ... E6M1 at width 8) reaches the
// baseline's successes. The binary search over the widths 4 5 6 8 10 16 32 assumes that
// passing is monotonic in the width (32 is FP32 and passes by definition); it evaluates every
// split of each width it probes, and runs the five tensors' searches in lockstep so that one
// batch holds every probe of a round (up to 5 x 7 configurations in flight). `scan` probes
// every width instead (more evaluations, and the true narrowest width when success is not
// monotonic).
//
// Block formats (`blocks`): after the widths, every block format of core::kBlockFormats is
// tried on each tensor in one more batch (the other four FP32), and counted as passing by the
// same rule. A tensor's block format "beats" its plain answer when it passes with fewer true
// bits per value (scales included) than the plain narrowest width; the narrowest such block
// format is reported. Block formats are candidates of this phase only.
//
// Non-monotonic widths: among the probed widths of a tensor, a width w is reported when a
// narrower probed width did better (more successes at its best split) — so passing at a
// width does not imply passing at every wider one, and the binary search's answer may be
// too wide.
#pragma once

#include <array>
#include <vector>

#include "vapr/planner/search/evaluator.h"

namespace vapr::planner::search {

struct WidthProbe {
  int width = 0;
  std::vector<std::pair<int, Evaluation>> splits;  ///< catalog index and result, catalog order
  int best_successes = 0;                          ///< most successes over the splits
  int best_split = -1;                             ///< catalog index of the first split with best_successes
  bool passed = false;                             ///< best_successes >= the baseline's
};

struct BlockProbe {
  int format = -1;  ///< block format index (search_space.h)
  double bits = 0;  ///< bits per value, the scale included
  Evaluation evaluation;
  bool passed = false;  ///< keeps the baseline's successes within the work constraint
};

struct TensorWidth {
  core::Tensor tensor = core::Tensor::kOutSpheres;
  int width = 32;                  ///< narrowest passing width found
  int format = -1;                 ///< the split that passed at `width` (best successes, first in catalog order)
  std::vector<WidthProbe> probes;  ///< probed widths, narrowest first
  std::vector<int> non_monotonic;  ///< probed widths that did worse than a narrower probed width
  std::vector<BlockProbe> blocks;  ///< every block format, core::kBlockFormats order (empty: not tried)
  /// The passing block format with the fewest bits when those are fewer than `width`; -1: none
  /// beat the plain answer.
  int block_beats_plain = -1;
};

struct WidthSearchResult {
  std::array<TensorWidth, core::kTensorCount> tensors;
};

/// The most configurations search_widths can ask for: the bisection's costliest path (or the
/// scan) over every split of each probed width, times the five tensors, plus the block batch.
int width_search_evaluations_at_most(bool scan, bool blocks);

/// `baseline` successes must be kept; evaluations go through `evaluator` (cache, batches).
WidthSearchResult search_widths(CachedEvaluator& evaluator, const Requirement& baseline, bool scan = false,
                                bool blocks = true);

}  // namespace vapr::planner::search
