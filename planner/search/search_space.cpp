// Catalog helpers, genome keys and the traffic model of the format search (search_space.h).
#include "vapr/planner/search/search_space.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <sstream>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"

namespace vapr::planner::search {

const std::vector<int>& catalog_widths() {
  static const std::vector<int> widths = [] {
    std::vector<int> w;
    for (const core::NamedFormat& f : core::kCatalog)
      if (std::find(w.begin(), w.end(), f.format.width()) == w.end()) w.push_back(f.format.width());
    std::sort(w.begin(), w.end());
    return w;
  }();
  return widths;
}

std::vector<int> formats_of_width(int width) {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(core::kCatalog.size()); ++i)
    if (core::kCatalog[i].format.width() == width) out.push_back(i);
  return out;
}

int fp32_index() {
  static const int index = find_format("E8M23");
  return index;
}

int block_index_base() { return static_cast<int>(core::kCatalog.size()); }

std::vector<int> block_format_indices() {
  std::vector<int> out;
  for (size_t i = 0; i < core::kBlockFormats.size(); ++i) out.push_back(block_index_base() + static_cast<int>(i));
  return out;
}

bool is_block_format(int index) {
  return index >= block_index_base() && index < block_index_base() + static_cast<int>(core::kBlockFormats.size());
}

bool has_block_format(const Genome& genome) {
  return std::any_of(genome.begin(), genome.end(), [](int index) { return is_block_format(index); });
}

namespace {
const core::BlockFormat& block_of(int index) {
  return core::kBlockFormats.at(static_cast<size_t>(index - block_index_base())).format;
}
}  // namespace

int format_width(int index) {
  if (is_block_format(index)) return block_of(index).element.width();
  return core::kCatalog.at(static_cast<size_t>(index)).format.width();
}

double format_bits(int index) {
  return is_block_format(index) ? block_of(index).bits_per_value() : static_cast<double>(format_width(index));
}

std::string format_label(int index) {
  if (is_block_format(index))
    return std::string(core::kBlockFormats[static_cast<size_t>(index - block_index_base())].name);
  return std::string(core::kCatalog.at(static_cast<size_t>(index)).name);
}

int find_format(const std::string& name) {
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  for (int i = 0; i < static_cast<int>(core::kCatalog.size()); ++i)
    if (lower(std::string(core::kCatalog[i].name)) == lower(name)) return i;
  for (int i : block_format_indices())
    if (lower(format_label(i)) == lower(name)) return i;
  return -1;
}

Genome fp32_genome() {
  Genome g;
  g.fill(fp32_index());
  return g;
}

Genome single_tensor_genome(core::Tensor tensor, int index) {
  Genome g = fp32_genome();
  g[static_cast<int>(tensor)] = index;
  return g;
}

int total_bits(const Genome& genome) {
  int bits = 0;
  for (int index : genome) bits += format_width(index);
  return bits;
}

double true_bits(const Genome& genome) {
  double bits = 0;
  for (int index : genome) bits += format_bits(index);
  return bits;
}

std::string genome_key(const Genome& genome) {
  std::string key;
  for (size_t t = 0; t < genome.size(); ++t) {
    if (t > 0) key += ',';
    key += format_label(genome[t]);
  }
  return key;
}

Genome parse_genome_key(const std::string& key, const std::string& where) {
  Genome g{};
  std::stringstream in(key);
  std::string part;
  size_t t = 0;
  while (std::getline(in, part, ',')) {
    if (t >= g.size())
      throw ConfigError(fmt::format("{}: configuration \"{}\" has more than {} formats", where, key, g.size()));
    const int index = find_format(part);
    if (index < 0)
      throw ConfigError(
          fmt::format("{}: configuration \"{}\": \"{}\" is not a catalog or block format", where, key, part));
    g[t++] = index;
  }
  if (t != g.size())
    throw ConfigError(fmt::format("{}: configuration \"{}\" has {} formats (expected {})", where, key, t, g.size()));
  return g;
}

core::PrecisionConfig genome_config(const Genome& genome, const std::string& name) {
  core::PrecisionConfig config;
  config.name = name;
  for (size_t t = 0; t < genome.size(); ++t) {
    if (is_block_format(genome[t])) {
      config.blocks[t] = block_of(genome[t]);
      config.formats[t] = config.blocks[t]->element;
    } else {
      config.formats[t] = core::kCatalog[static_cast<size_t>(genome[t])].format;
    }
  }
  return config;
}

TensorTraffic tensor_traffic(const motion::PlannerOptions& o, int spheres) {
  using core::Tensor;
  TensorTraffic tt;
  const uint64_t ik_rows = static_cast<uint64_t>(o.ik_seeds) * o.ik_lbfgs.line_search.count * spheres;
  const uint64_t to_rows = static_cast<uint64_t>(o.to_seeds) * o.to_lbfgs.line_search.count * o.horizon * spheres;
  // IK evaluates one configuration per candidate with the point collision (closest_pt);
  // trajectory optimisation H waypoints with the swept collision (closest_pt_swept).
  for (Tensor t : {Tensor::kOutSpheres, Tensor::kGradOutSpheres, Tensor::kOutVec}) {
    tt.ik_values[static_cast<int>(t)] = 4 * ik_rows;
    tt.to_values[static_cast<int>(t)] = 4 * to_rows;
  }
  tt.ik_values[static_cast<int>(Tensor::kClosestPt)] = 4 * ik_rows;
  tt.to_values[static_cast<int>(Tensor::kClosestPtSwept)] = 4 * to_rows;
  tt.ik_iterations = o.ik_iterations;
  tt.to_iterations = o.to_iterations;
  return tt;
}

double traffic_bytes(const Genome& genome, const TensorTraffic& tt) {
  double bytes = 0;
  const core::PrecisionConfig config = genome_config(genome, "traffic");
  for (size_t t = 0; t < genome.size(); ++t) {
    const core::Tensor tensor = static_cast<core::Tensor>(t);
    bytes += static_cast<double>(config.storage_bytes(tensor, tt.ik_values[t])) * tt.ik_iterations;
    bytes += static_cast<double>(config.storage_bytes(tensor, tt.to_values[t])) * tt.to_iterations;
  }
  return bytes;
}

double traffic_reduction(const Genome& genome, const TensorTraffic& tt) {
  const double fp32 = traffic_bytes(fp32_genome(), tt);
  return fp32 > 0 ? 1.0 - traffic_bytes(genome, tt) / fp32 : 0.0;
}

}  // namespace vapr::planner::search
