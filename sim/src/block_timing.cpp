// The OCP MX block converters clocked by SystemC; see vapr/sim/block_timing.h.
#include "vapr/sim/block_timing.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <systemc>

#include "isolated_run.h"
#include "memory_path.h"
#include "vapr/core/block_convert.h"
#include "vapr/core/block_format.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"
#include "vapr/rtl/models.h"

namespace vapr::sim {

// The JSON form of one direction's timing (the child's answer and the report's records).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(BlockDirectionTiming, pipe_regs, latency_min, latency_max, values_per_cycle, cycles,
                                   stall_cycles)

namespace {

int unit_of(const std::string& format) {
  const auto& units = rtl::BlockModel::units();
  for (size_t u = 0; u < units.size(); ++u)
    if (core::block_format_name(units[u].format) == format) return static_cast<int>(u);
  throw ConfigError(fmt::format("sim --block '{}': the block units are {}", format, [] {
    std::string names;
    for (const std::string& n : block_unit_formats()) names += (names.empty() ? "" : ", ") + n;
    return names;
  }()));
}

// One block unit as the SystemC top drives it: an OCP MX unit of vapr_verif_block_top or the
// NVFP4 pair of vapr_verif_nvfp4_top, and vapr::core's results to check it against.
class BlockUnit {
 public:
  struct Outputs {
    bool in_ready = false, out_valid = false;
    std::vector<uint32_t> data;  // codes (quant) or FP32 bits (dequant)
    uint32_t scale = 0;
  };
  virtual ~BlockUnit() = default;
  virtual int quant_regs() const = 0;
  virtual int dequant_regs() const = 0;
  virtual void reset() = 0;
  virtual void set_quant(const std::vector<uint32_t>& values, bool in_valid, bool out_ready) = 0;
  virtual Outputs quant() = 0;
  virtual void set_dequant(const std::vector<uint32_t>& codes, uint32_t scale, bool in_valid, bool out_ready) = 0;
  virtual Outputs dequant() = 0;
  virtual void tick() = 0;
  /// core's encode of one block (returns the scale) and decode.
  virtual uint32_t encode(const float* values, uint32_t* codes) const = 0;
  virtual void decode(uint32_t scale, const uint32_t* codes, float* values) const = 0;
};

class MxUnit final : public BlockUnit {
 public:
  explicit MxUnit(int unit) : unit_(unit), config_(rtl::BlockModel::units()[static_cast<size_t>(unit)]) {}
  int quant_regs() const override { return config_.quant_regs; }
  int dequant_regs() const override { return config_.dequant_regs; }
  void reset() override { model_.reset(); }
  void set_quant(const std::vector<uint32_t>& values, bool in_valid, bool out_ready) override {
    rtl::BlockModel::QuantInputs in;
    std::copy(values.begin(), values.end(), in.values.begin());
    in.in_valid = in_valid;
    in.out_ready = out_ready;
    model_.set_quant_inputs(unit_, in);
    model_.set_dequant_inputs(unit_, {});  // the other direction idles
  }
  Outputs quant() override {
    const rtl::BlockModel::QuantOutputs o = model_.quant_outputs(unit_);
    return {o.in_ready, o.out_valid, {o.codes.begin(), o.codes.end()}, o.scale};
  }
  void set_dequant(const std::vector<uint32_t>& codes, uint32_t scale, bool in_valid, bool out_ready) override {
    rtl::BlockModel::DequantInputs in;
    std::copy(codes.begin(), codes.end(), in.codes.begin());
    in.scale = scale;
    in.in_valid = in_valid;
    in.out_ready = out_ready;
    model_.set_dequant_inputs(unit_, in);
    model_.set_quant_inputs(unit_, {});
  }
  Outputs dequant() override {
    const rtl::BlockModel::DequantOutputs o = model_.dequant_outputs(unit_);
    return {o.in_ready, o.out_valid, {o.values.begin(), o.values.end()}, 0};
  }
  void tick() override { model_.tick(); }
  uint32_t encode(const float* values, uint32_t* codes) const override {
    return core::mx_encode_block(values, kMx, config_.format.element, codes);
  }
  void decode(uint32_t scale, const uint32_t* codes, float* values) const override {
    core::mx_decode_block(scale, codes, kMx, config_.format.element, values);
  }

 private:
  static constexpr int kMx = rtl::BlockModel::kBlockSize;
  rtl::BlockModel model_;
  int unit_;
  rtl::BlockModel::UnitConfig config_;
};

// NVFP4 under one tensor scale, the one core derives from the whole stream (one tensor).
class Nvfp4Unit final : public BlockUnit {
 public:
  explicit Nvfp4Unit(float tensor_scale) : tensor_scale_(tensor_scale) {
    model_.set_tensor_scale(std::bit_cast<uint32_t>(tensor_scale));
  }
  int quant_regs() const override { return rtl::Nvfp4Model::kLatency; }
  int dequant_regs() const override { return rtl::Nvfp4Model::kLatency; }
  void reset() override { model_.reset(); }
  void set_quant(const std::vector<uint32_t>& values, bool in_valid, bool out_ready) override {
    rtl::Nvfp4Model::QuantInputs in;
    std::copy(values.begin(), values.end(), in.values.begin());
    in.in_valid = in_valid;
    in.out_ready = out_ready;
    model_.set_quant_inputs(in);
    model_.set_dequant_inputs({});
  }
  Outputs quant() override {
    const rtl::Nvfp4Model::QuantOutputs o = model_.quant_outputs();
    return {o.in_ready, o.out_valid, {o.codes.begin(), o.codes.end()}, o.scale};
  }
  void set_dequant(const std::vector<uint32_t>& codes, uint32_t scale, bool in_valid, bool out_ready) override {
    rtl::Nvfp4Model::DequantInputs in;
    std::copy(codes.begin(), codes.end(), in.codes.begin());
    in.scale = scale;
    in.in_valid = in_valid;
    in.out_ready = out_ready;
    model_.set_dequant_inputs(in);
    model_.set_quant_inputs({});
  }
  Outputs dequant() override {
    const rtl::Nvfp4Model::DequantOutputs o = model_.dequant_outputs();
    return {o.in_ready, o.out_valid, {o.values.begin(), o.values.end()}, 0};
  }
  void tick() override { model_.tick(); }
  uint32_t encode(const float* values, uint32_t* codes) const override {
    return core::nvfp4_encode_block(values, kNv, tensor_scale_, codes);
  }
  void decode(uint32_t scale, const uint32_t* codes, float* values) const override {
    core::nvfp4_decode_block(scale, codes, kNv, tensor_scale_, values);
  }

 private:
  static constexpr int kNv = rtl::Nvfp4Model::kBlockSize;
  rtl::Nvfp4Model model_;
  float tensor_scale_;
};

using Block = std::vector<uint32_t>;

// One block unit driven cycle by cycle, the quantiser first, then the dequantiser on the
// quantiser's codes and scales (SystemC elaborates once, so one module runs both phases): a
// block offered whenever one is left, the result taken when the sink is ready. At each rising
// edge the handshakes of the cycle that edge ends are sampled (the model's settled outputs),
// the edge is applied, then the next cycle's inputs are driven.
class BlockTop : public sc_core::sc_module {
 public:
  // One direction's stream and what was counted on it.
  struct Phase {
    std::vector<Block> inputs, results;  // FP32 bits -> codes (quant), codes -> FP32 bits (dequant)
    std::vector<uint32_t> scales;        // quant: produced; dequant: consumed
    std::vector<int> latencies;
    uint64_t first_accept = 0, last_result = 0, stall_cycles = 0;
    size_t next = 0;
    std::deque<uint64_t> accept_edges;
  };

  SC_HAS_PROCESS(BlockTop);
  BlockTop(sc_core::sc_module_name name, BlockUnit& unit, std::vector<Block> values, bool sink_stalls)
      : sc_core::sc_module(name),
        clock_("clock", sc_core::sc_time(1, sc_core::SC_NS)),
        unit_(unit),
        sink_stalls_(sink_stalls) {
    quant.inputs = std::move(values);
    unit_.reset();
    drive();
    SC_METHOD(tick);
    sensitive << clock_.posedge_event();
    dont_initialize();
  }

  Phase quant, dequant;

 private:
  Phase& phase() { return dequant_phase_ ? dequant : quant; }

  void tick() {
    ++edge_;
    Phase& p = phase();
    const BlockUnit::Outputs out = dequant_phase_ ? unit_.dequant() : unit_.quant();
    const bool accepted = in_valid_ && out.in_ready;
    const bool delivered = out.out_valid && out_ready_;
    if (delivered) {
      p.results.push_back(out.data);
      if (!dequant_phase_) p.scales.push_back(out.scale);
    }
    if (in_valid_ && !accepted) ++p.stall_cycles;
    if (accepted) {
      if (p.first_accept == 0) p.first_accept = edge_;
      p.accept_edges.push_back(edge_);
      ++p.next;
    }
    if (delivered) {
      p.latencies.push_back(static_cast<int>(edge_ - p.accept_edges.front()));
      p.accept_edges.pop_front();
      p.last_result = edge_;
    }
    unit_.tick();
    if (p.results.size() == p.inputs.size()) {
      if (dequant_phase_) {
        sc_core::sc_stop();
        return;
      }
      dequant_phase_ = true;  // the dequantiser takes the quantiser's output, back to back
      dequant.inputs = quant.results;
      dequant.scales = quant.scales;
    }
    drive();
    if (edge_ > 8 * (quant.inputs.size() + 16)) throw Error("sim --block: the block unit stopped delivering");
  }

  // The inputs of the cycle that starts now.
  void drive() {
    Phase& p = phase();
    in_valid_ = p.next < p.inputs.size();
    out_ready_ = !sink_stalls_ || edge_ % 2 == 0;
    const size_t b = in_valid_ ? p.next : 0;
    if (dequant_phase_)
      unit_.set_dequant(p.inputs[b], p.scales[b], in_valid_, out_ready_);
    else
      unit_.set_quant(p.inputs[b], in_valid_, out_ready_);
  }

  sc_core::sc_clock clock_;
  BlockUnit& unit_;
  bool sink_stalls_;
  bool dequant_phase_ = false, in_valid_ = false, out_ready_ = false;
  uint64_t edge_ = 0;
};

BlockDirectionTiming timing_of(const BlockTop::Phase& top, int pipe_regs, uint64_t blocks, int block_size) {
  BlockDirectionTiming t;
  t.pipe_regs = pipe_regs;
  t.latency_min = *std::min_element(top.latencies.begin(), top.latencies.end());
  t.latency_max = *std::max_element(top.latencies.begin(), top.latencies.end());
  t.cycles = top.last_result - top.first_accept + 1;
  // Sustained: values over the accepting span (the pipeline fill is the latency, reported apart).
  t.values_per_cycle =
      static_cast<double>(blocks * static_cast<uint64_t>(block_size)) / static_cast<double>(t.cycles - t.latency_max);
  t.stall_cycles = top.stall_cycles;
  return t;
}

// In the child process: both directions, every block checked against vapr::core.
nlohmann::json run_block_unit(const std::string& format, uint64_t blocks, bool sink_stalls) {
  const bool nvfp4 = format == "nvfp4";
  const int block_size = nvfp4 ? rtl::Nvfp4Model::kBlockSize : rtl::BlockModel::kBlockSize;
  const std::vector<uint32_t> tensor = detail::synthetic_tensor(blocks * static_cast<uint64_t>(block_size), 11);
  std::vector<float> floats(tensor.size());
  for (size_t i = 0; i < tensor.size(); ++i) floats[i] = std::bit_cast<float>(tensor[i]);
  std::unique_ptr<BlockUnit> unit;
  if (nvfp4)
    unit = std::make_unique<Nvfp4Unit>(core::nvfp4_tensor_scale(floats.data(), floats.size()));
  else
    unit = std::make_unique<MxUnit>(unit_of(format));
  std::vector<Block> values(blocks);
  for (uint64_t b = 0; b < blocks; ++b)
    values[b].assign(tensor.begin() + b * block_size, tensor.begin() + (b + 1) * block_size);
  BlockTop top("block_top", *unit, values, sink_stalls);
  sc_core::sc_start();
  uint64_t checked = 0, mismatches = 0;
  std::vector<uint32_t> codes(static_cast<size_t>(block_size));
  std::vector<float> decoded(static_cast<size_t>(block_size));
  for (uint64_t b = 0; b < blocks; ++b) {
    const uint32_t scale = unit->encode(&floats[b * block_size], codes.data());
    unit->decode(scale, codes.data(), decoded.data());
    mismatches += scale != top.quant.scales[b];
    for (size_t i = 0; i < codes.size(); ++i) {
      mismatches += codes[i] != top.quant.results[b][i];
      mismatches += std::bit_cast<uint32_t>(decoded[i]) != top.dequant.results[b][i];
    }
    checked += 2 * static_cast<uint64_t>(block_size) + 1;
  }
  nlohmann::json out;
  out["block_size"] = block_size;
  out["quant"] = timing_of(top.quant, unit->quant_regs(), blocks, block_size);
  out["dequant"] = timing_of(top.dequant, unit->dequant_regs(), blocks, block_size);
  out["values_checked"] = checked;
  out["mismatches"] = mismatches;
  return out;
}

}  // namespace

std::vector<std::string> block_unit_formats() {
  std::vector<std::string> names;
  for (const auto& u : rtl::BlockModel::units()) names.push_back(core::block_format_name(u.format));
  names.emplace_back("nvfp4");
  return names;
}

BlockUnitTiming measure_block_unit(const std::string& format, uint64_t blocks, bool sink_stalls) {
  if (format != "nvfp4") unit_of(format);  // a known format, checked before the child starts
  if (blocks < 1 || blocks > (uint64_t{1} << 20))
    throw ConfigError(fmt::format("sim --blocks {}: expected 1..1048576", blocks));
  const nlohmann::json j = detail::run_isolated([&] { return run_block_unit(format, blocks, sink_stalls); });
  BlockUnitTiming t;
  t.format = format;
  t.block_size = j.at("block_size");
  t.blocks = blocks;
  t.sink_stalls = sink_stalls;
  t.quant = j.at("quant").get<BlockDirectionTiming>();
  t.dequant = j.at("dequant").get<BlockDirectionTiming>();
  t.values_checked = j.at("values_checked");
  t.mismatches = j.at("mismatches");
  return t;
}

std::string block_timing_json(const std::vector<BlockUnitTiming>& runs, const std::string& command) {
  nlohmann::ordered_json j;
  j["schema"] = kBlockTimingSchema;
  j["runs"] = nlohmann::ordered_json::array();
  for (const BlockUnitTiming& t : runs)
    j["runs"].push_back({{"format", t.format},
                         {"block_size", t.block_size},
                         {"blocks", t.blocks},
                         {"sink_stalls", t.sink_stalls},
                         {"quant", nlohmann::json(t.quant)},
                         {"dequant", nlohmann::json(t.dequant)},
                         {"values_checked", t.values_checked},
                         {"mismatches", t.mismatches}});
  j["provenance"] = {
      {"machine", cpu_description()}, {"revision", git_revision()}, {"time", utc_timestamp()}, {"command", command}};
  return j.dump(1) + "\n";
}

std::string block_timing_markdown(const std::vector<BlockUnitTiming>& runs, const std::string& command) {
  std::string md = fmt::format(
      "# Block converters (OCP MX, NVFP4) in the SystemC model\n\n"
      "Machine: {}; revision {}; {}.\nCommand: `{}`\n\n"
      "rtl/vapr_block_quant and vapr_block_dequant (Verilated, one unit per MX format with "
      "vapr_verif_block_top's pipeline registers; blocks of 32) and vapr_nvfp4_quant / vapr_nvfp4_dequant "
      "(vapr_verif_nvfp4_top, blocks of 16, one register each, the tensor scale core derives from the whole "
      "stream) clocked by SystemC, one block offered a "
      "cycle, the sink ready every cycle or, with *sink stalls*, every other cycle. *latency*: accept edge to "
      "result edge, min / max over the blocks; *values/cycle*: sustained over the accepting span; *stalls*: "
      "cycles a block waited at the unit's input. Every block's codes, scale and decoded values are compared "
      "with vapr::core.\n\n"
      "| format | block | blocks | sink stalls | quant regs | quant latency | quant values/cycle | quant stalls | "
      "dequant regs | dequant latency | dequant values/cycle | dequant stalls | values checked | mismatches "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
      cpu_description(), git_revision(), utc_timestamp(), command);
  for (const BlockUnitTiming& t : runs)
    md += fmt::format("| {} | {} | {} | {} | {} | {} / {} | {:.2f} | {} | {} | {} / {} | {:.2f} | {} | {} | {} |\n",
                      t.format, t.block_size, t.blocks, t.sink_stalls ? "yes" : "no", t.quant.pipe_regs,
                      t.quant.latency_min, t.quant.latency_max, t.quant.values_per_cycle, t.quant.stall_cycles,
                      t.dequant.pipe_regs, t.dequant.latency_min, t.dequant.latency_max, t.dequant.values_per_cycle,
                      t.dequant.stall_cycles, t.values_checked, t.mismatches);
  return md;
}

}  // namespace vapr::sim
