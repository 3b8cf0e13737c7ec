// Reader of sim/'s converter timing table (vapr.converter-timing/1) and the worst-case
// ConverterCost of a precision configuration; see converter_timing.h.
#include "vapr/gpu_model/converter_timing.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vapr/core/converter_path.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/json_fields.h"

namespace vapr::gpu_model {

using Json = nlohmann::json;

ConverterTiming load_converter_timing(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path))
    throw ConfigError(
        fmt::format("{}: cannot read converter timing (write one with `vapr sim --sweep catalog "
                    "--out reports/sim`, or pass --converter FILE)",
                    file));
  ConverterTiming timing = parse_converter_timing(vapr::read_text_file(path), file);
  if (const std::filesystem::path blocks = path.parent_path() / "block_timing.json"; std::filesystem::exists(blocks))
    load_block_timing(blocks, timing);
  return timing;
}

void load_block_timing(const std::filesystem::path& path, ConverterTiming& timing) {
  const std::string file = path.string();
  const Json root = vapr::read_json_file(path);
  const JsonFields r(file);
  const std::string schema = r.string(root, "", "schema");
  if (schema != "vapr.block-timing/2") r.fail("/schema", fmt::format("'{}' (expected 'vapr.block-timing/2')", schema));
  const Json& runs = r.member(root, "", "runs");
  if (!runs.is_array()) r.fail("/runs", "expected an array");
  timing.blocks.clear();
  for (size_t i = 0; i < runs.size(); ++i) {
    const Json& run = runs[i];
    const std::string at = fmt::format("/runs/{}", i);
    BlockTimingEntry e;
    e.format_name = r.string(run, at, "format");
    try {
      e.format = core::parse_block_format(e.format_name);
    } catch (const ConfigError& err) {
      r.fail(at + "/format", err.what());
    }
    const uint64_t block_size = r.count(run, at, "block_size", 1);
    if (block_size != static_cast<uint64_t>(e.format.block_size))
      r.fail(at + "/block_size",
             fmt::format("{}, but {} blocks hold {}", block_size, e.format_name, e.format.block_size));
    if (core::kConverterValuesPerSmCycle % e.format.block_size != 0)
      r.fail(at + "/block_size", fmt::format("{} does not divide the {} values an SM converts a cycle", block_size,
                                             core::kConverterValuesPerSmCycle));
    e.pairs_per_sm = core::kConverterValuesPerSmCycle / e.format.block_size;
    if (const uint64_t bad = r.count(run, at, "mismatches", 0); bad > 0)
      r.fail(at + "/mismatches", fmt::format("{} values differ from vapr::core: that unit's timing is not used", bad));
    const Json& quant = r.member(run, at, "quant");
    const Json& dequant = r.member(run, at, "dequant");
    e.quant_latency_cycles = r.number(quant, at + "/quant", "latency_max", 0);
    e.dequant_latency_cycles = r.number(dequant, at + "/dequant", "latency_max", 0);
    e.quant_values_per_cycle = r.number(quant, at + "/quant", "values_per_cycle", 1e-9);
    e.dequant_values_per_cycle = r.number(dequant, at + "/dequant", "values_per_cycle", 1e-9);
    timing.blocks.push_back(std::move(e));
  }
  timing.blocks_file = file;
}

const BlockTimingEntry* ConverterTiming::block_entry_for(const core::BlockFormat& format) const {
  for (const BlockTimingEntry& e : blocks)
    if (e.format == format) return &e;
  return nullptr;
}

ConverterTiming parse_converter_timing(std::string_view text, std::string_view source) {
  const std::string file(source);
  const Json root = vapr::parse_json(text, source);
  const JsonFields r(file);
  const std::string schema = r.string(root, "", "schema");
  if (schema != kConverterTimingSchema)
    r.fail("/schema", fmt::format("'{}' (expected '{}')", schema, kConverterTimingSchema));

  ConverterTiming timing;
  timing.file = file;
  timing.device = r.string(root, "", "device");
  const Json& records = r.member(root, "", "records");
  if (!records.is_array() || records.empty()) r.fail("/records", "expected a non-empty array");
  for (size_t i = 0; i < records.size(); ++i) {
    const Json& rec = records[i];
    const std::string at = fmt::format("/records/{}", i);
    ConverterTimingEntry e;
    e.format_name = r.string(rec, at, "format");
    try {
      e.format = core::parse_format(e.format_name);
    } catch (const ConfigError& err) {
      r.fail(at + "/format", err.what());
    }
    e.width_bits = static_cast<int>(r.number(rec, at, "width_bits", 1));
    e.units_per_sm = static_cast<int>(r.number(rec, at, "units_per_sm", 1));
    const Json& unit = r.member(rec, at, "unit");
    const Json& pack = r.member(unit, at + "/unit", "pack");
    const Json& unpack = r.member(unit, at + "/unit", "unpack");
    e.pack_latency_cycles = r.number(pack, at + "/unit/pack", "latency_cycles", 0);
    e.unpack_latency_cycles = r.number(unpack, at + "/unit/unpack", "latency_cycles", 0);
    e.pack_values_per_cycle = r.number(pack, at + "/unit/pack", "values_per_cycle", 1e-9);
    e.unpack_values_per_cycle = r.number(unpack, at + "/unit/unpack", "values_per_cycle", 1e-9);
    // Lanes are what sim/ writes beside the rates; the model does not need them (a hand-made
    // table may leave them out, 0), synth's share report does.
    if (pack.contains("lanes")) e.pack_lanes = static_cast<int>(r.number(pack, at + "/unit/pack", "lanes", 1));
    if (unpack.contains("lanes")) e.unpack_lanes = static_cast<int>(r.number(unpack, at + "/unit/unpack", "lanes", 1));
    const Json& sm = r.member(rec, at, "sm");
    for (const char* direction : {"load", "store"}) {
      const Json& phase = r.member(sm, at + "/sm", direction);
      e.sm_ops_per_value =
          std::max(e.sm_ops_per_value, r.number(phase, fmt::format("{}/sm/{}", at, direction), "sm_ops_per_value", 0));
    }
    timing.entries.push_back(std::move(e));
  }
  return timing;
}

const ConverterTimingEntry& ConverterTiming::entry_for(const core::FpFormat& format) const {
  for (const ConverterTimingEntry& e : entries)
    if (e.format.exp_bits == format.exp_bits && e.format.man_bits == format.man_bits) return e;
  for (const ConverterTimingEntry& e : entries)
    if (e.format.values_per_word() == format.values_per_word()) return e;
  throw ConfigError(fmt::format("{}: no converter timing for format {} (E{}M{}) or any format of its storage width",
                                file, core::format_name(format), format.exp_bits, format.man_bits));
}

ConverterCost ConverterTiming::cost_for(const core::PrecisionConfig& config) const {
  ConverterCost cost;
  bool any = false;
  for (size_t t = 0; t < config.formats.size(); ++t) {
    const core::FpFormat& f = config.formats[t];
    if (f.is_fp32()) continue;
    const ConverterTimingEntry& e = entry_for(f);
    double latency = std::max(e.pack_latency_cycles, e.unpack_latency_cycles);
    double throughput = std::min(e.pack_values_per_cycle, e.unpack_values_per_cycle) * e.units_per_sm;
    // A block-format tensor goes through the block converters (pairs_per_sm per SM) where measured.
    if (const std::optional<core::BlockFormat>& block = config.blocks[t]; block)
      if (const BlockTimingEntry* b = block_entry_for(*block)) {
        latency = std::max(b->quant_latency_cycles, b->dequant_latency_cycles);
        throughput = std::min(b->quant_values_per_cycle, b->dequant_values_per_cycle) * b->pairs_per_sm;
      }
    if (!any) {
      cost.latency_cycles = latency;
      cost.values_per_cycle_per_sm = throughput;
      cost.sm_issue_slots_per_value = e.sm_ops_per_value;
      any = true;
      continue;
    }
    cost.latency_cycles = std::max(cost.latency_cycles, latency);
    cost.values_per_cycle_per_sm = std::min(cost.values_per_cycle_per_sm, throughput);
    cost.sm_issue_slots_per_value = std::max(cost.sm_issue_slots_per_value, e.sm_ops_per_value);
  }
  return cost;
}

}  // namespace vapr::gpu_model
