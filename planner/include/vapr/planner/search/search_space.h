// The space the format search walks: one catalog format per tensor (a Genome of five catalog
// indices), the catalog's widths, the bits and the memory traffic of a configuration.
//
// Traffic model (what "traffic reduction" means in the search reports): the bytes the five
// tensors occupy, packed as core/pack.h packs them (floor(32 / width) codes per 32-bit word),
// summed over one IK iteration and one trajectory-optimisation iteration at the planner's
// batch shapes (seeds x line-search points, horizon, spheres) and weighted by each phase's
// iteration count. Each tensor is written once and read at least once per iteration in both
// phases, so the ratio to FP32 is the traffic ratio of those accesses.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vapr/planner/motion/motion_planner.h"
#include "vapr/core/catalog.h"
#include "vapr/core/precision_config.h"
#include "vapr/core/tensors.h"

namespace vapr::planner::search {

/// One format index per tensor, in core::Tensor order: [0, kCatalog.size()) a catalog entry,
/// from block_index_base() on an entry of core::kBlockFormats (the block formats are candidates
/// of phase 1 only; NSGA-II's genes stay in the catalog).
using Genome = std::array<int, core::kTensorCount>;

/// The first block-format index (core::kCatalog.size()).
int block_index_base();
/// The indices of core::kBlockFormats, in its order.
std::vector<int> block_format_indices();
/// Whether `index` is a block format's.
bool is_block_format(int index);
/// Whether any tensor of `genome` has a block format.
bool has_block_format(const Genome& genome);

/// The catalog's widths, narrowest first: 4 5 6 8 10 16 32.
const std::vector<int>& catalog_widths();
/// Catalog indices of the formats of `width`, catalog order (empty for a width not in it).
std::vector<int> formats_of_width(int width);
/// Catalog index of the FP32 entry (E8M23).
int fp32_index();
/// Width of catalog entry `index`; a block format's element width.
int format_width(int index);
/// True storage bits per value: the width, or a block format's with its scale (MXFP4 4.25).
double format_bits(int index);
/// Catalog name of entry `index` ("E4M3"), or the block format's ("mxfp4").
std::string format_label(int index);
/// Index of a catalog or block format name (case-insensitive); -1 if none.
int find_format(const std::string& name);

/// Every tensor FP32.
Genome fp32_genome();
/// FP32 everywhere but `tensor`, which gets catalog entry `index`.
Genome single_tensor_genome(core::Tensor tensor, int index);
/// Sum of the five widths (a block format counts its element width; see true_bits).
int total_bits(const Genome& genome);
/// Sum of the five formats' bits per value, block scales included (MXFP4 4.25).
double true_bits(const Genome& genome);
/// "E4M3,E8M23,..." (tensor order); the cache key of an evaluation.
std::string genome_key(const Genome& genome);
/// Inverse of genome_key; throws ConfigError naming `where` on a bad key.
Genome parse_genome_key(const std::string& key, const std::string& where);
/// The precision configuration of a genome (catalog and block formats, fake-quant storage).
core::PrecisionConfig genome_config(const Genome& genome, const std::string& name);

/// Values of each tensor per planning iteration mix (see the traffic model above).
struct TensorTraffic {
  std::array<uint64_t, core::kTensorCount> ik_values{}, to_values{};
  int ik_iterations = 0, to_iterations = 0;
};
/// The tensors' sizes for the planner's shapes and `spheres` collision spheres.
TensorTraffic tensor_traffic(const motion::PlannerOptions& options, int spheres);
/// Packed bytes of the five tensors under `genome` (a block format's scales included).
double traffic_bytes(const Genome& genome, const TensorTraffic& traffic);
/// 1 - traffic_bytes(genome) / traffic_bytes(FP32).
double traffic_reduction(const Genome& genome, const TensorTraffic& traffic);

}  // namespace vapr::planner::search
