// Verilated-model wrappers; see vapr/rtl/models.h.
#include "vapr/rtl/models.h"

#include <fmt/format.h>

#include <cstdlib>
#include <cstring>

#include "Vvapr_verif_block_top.h"
#include "Vvapr_verif_codec_top.h"
#include "Vvapr_verif_fixed_top.h"
#include "Vvapr_verif_m0_top.h"
#include "Vvapr_verif_multi_top.h"
#include "Vvapr_verif_nvfp4_top.h"
#include "Vvapr_verif_pipe_top.h"
#include "Vvapr_verif_wave_top.h"
#include "verilated.h"
#include "verilated_fst_c.h"
#include "vapr/core/block_convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

namespace vapr::rtl {
namespace {

// Bits [lsb, lsb + width) of a little-endian array of 32-bit words (width <= 32).
uint32_t bits_of(const uint32_t* words, int lsb, int width) {
  uint64_t v = words[lsb / 32];
  if ((lsb % 32) + width > 32) v |= uint64_t{words[lsb / 32 + 1]} << 32;
  return static_cast<uint32_t>((v >> (lsb % 32)) & ((uint64_t{1} << width) - 1));
}

core::FpFormat format_from_fields(int e, int m, int specials, bool saturate, int rounding, bool ftz) {
  core::FpFormat f;
  f.exp_bits = static_cast<int8_t>(e);
  f.man_bits = static_cast<int8_t>(m);
  f.specials = static_cast<core::Specials>(specials);
  f.overflow = saturate ? core::Overflow::kSaturate : core::Overflow::kInfOrNan;
  f.rounding = static_cast<core::Rounding>(rounding);
  f.subnormals = ftz ? core::Subnormals::kFlush : core::Subnormals::kKeep;
  return f;
}

// The slot formats of a fixed-format top, from its slots_o port (16 bits per slot).
template <class Top>
std::vector<core::FpFormat> read_slots(Top& top) {
  top.eval();
  const uint32_t* words = top.slots_o.data();
  const int count = static_cast<int>(sizeof(top.slots_o) / 2);
  std::vector<core::FpFormat> slots;
  for (int s = 0; s < count; ++s) {
    const uint32_t d = bits_of(words, 16 * s, 16);
    if (d == 0) break;  // the port's padding up to whole words (no slot has E = 0)
    slots.push_back(
        format_from_fields((d >> 11) & 0xF, (d >> 6) & 0x1F, (d >> 4) & 3, (d >> 3) & 1, (d >> 1) & 3, d & 1));
  }
  return slots;
}

int slot_in(const std::vector<core::FpFormat>& slots, const core::FpFormat& format) {
  for (size_t s = 0; s < slots.size(); ++s)
    if (slots[s] == format) return static_cast<int>(s);
  return -1;
}

// Drives lanes_per_eval inputs per eval through a top whose enc_*/dec_* ports hold every slot's lanes.
template <class Top>
void encode_slots(Top& top, int lanes_per_eval, size_t slots, const uint32_t* in, const uint32_t* random, size_t n,
                  uint32_t* out, size_t stride) {
  const uint32_t* results = top.enc_out_o.data();
  const size_t width = static_cast<size_t>(lanes_per_eval);
  for (size_t i = 0; i < n; i += width) {
    const size_t lanes = std::min(width, n - i);
    for (size_t l = 0; l < width; ++l) {
      top.enc_in_i[l] = l < lanes ? in[i + l] : 0u;
      top.enc_rand_i[l] = (random && l < lanes) ? random[i + l] : 0u;
    }
    top.eval();
    for (size_t s = 0; s < slots; ++s)
      for (size_t l = 0; l < lanes; ++l) out[s * stride + i + l] = results[s * width + l];
  }
}

template <class Top>
void decode_slots(Top& top, int lanes_per_eval, size_t slots, const uint32_t* in, size_t n, uint32_t* out,
                  size_t stride) {
  const uint32_t* results = top.dec_out_o.data();
  const size_t width = static_cast<size_t>(lanes_per_eval);
  for (size_t i = 0; i < n; i += width) {
    const size_t lanes = std::min(width, n - i);
    for (size_t l = 0; l < width; ++l) top.dec_in_i[l] = l < lanes ? in[i + l] : 0u;
    top.eval();
    for (size_t s = 0; s < slots; ++s)
      for (size_t l = 0; l < lanes; ++l) out[s * stride + i + l] = results[s * width + l];
  }
}

}  // namespace

// ---------------------------------------------------------------- FixedModel

struct FixedModel::Impl {
  VerilatedContext context;
  Vvapr_verif_fixed_top top{&context, "fixed"};    // encoders
  Vvapr_verif_codec_top codec{&context, "codec"};  // decoders, packers, unpackers
};

FixedModel::FixedModel() : impl_(std::make_unique<Impl>()) { slots_ = read_slots(impl_->top); }
FixedModel::~FixedModel() = default;

int FixedModel::slot_of(const core::FpFormat& format) const { return slot_in(slots_, format); }

void FixedModel::encode(const uint32_t* in, const uint32_t* random, size_t n, uint32_t* out, size_t stride) {
  encode_slots(impl_->top, kLanes, slots_.size(), in, random, n, out, stride);
}

void FixedModel::decode(const uint32_t* in, size_t n, uint32_t* out, size_t stride) {
  decode_slots(impl_->codec, kLanes, slots_.size(), in, n, out, stride);
}

void FixedModel::pack(const uint32_t* values, const uint32_t* random, uint32_t* words) {
  Vvapr_verif_codec_top& top = impl_->codec;
  for (int l = 0; l < kPackLanes; ++l) {
    top.pack_in_i[l] = values[l];
    top.pack_rand_i[l] = random ? random[l] : 0u;
  }
  top.eval();
  for (size_t s = 0; s < slots_.size(); ++s) words[s] = top.pack_out_o[s];
}

void FixedModel::unpack(uint32_t word, uint32_t* out) {
  Vvapr_verif_codec_top& top = impl_->codec;
  top.unpack_in_i = word;
  top.eval();
  for (size_t i = 0; i < slots_.size() * kPackLanes; ++i) out[i] = top.unpack_out_o[i];
}

// ---------------------------------------------------------------- NoMantissaModel

struct NoMantissaModel::Impl {
  VerilatedContext context;
  Vvapr_verif_m0_top top{&context, "m0"};
};

NoMantissaModel::NoMantissaModel() : impl_(std::make_unique<Impl>()) { slots_ = read_slots(impl_->top); }
NoMantissaModel::~NoMantissaModel() = default;

int NoMantissaModel::slot_of(const core::FpFormat& format) const { return slot_in(slots_, format); }

void NoMantissaModel::encode(const uint32_t* in, const uint32_t* random, size_t n, uint32_t* out, size_t stride) {
  encode_slots(impl_->top, kLanes, slots_.size(), in, random, n, out, stride);
}

void NoMantissaModel::decode(const uint32_t* in, size_t n, uint32_t* out, size_t stride) {
  decode_slots(impl_->top, kLanes, slots_.size(), in, n, out, stride);
}

// ---------------------------------------------------------------- MultiModel

struct MultiModel::Impl {
  VerilatedContext context;
  Vvapr_verif_multi_top top{&context, "multi"};
};

// vapr_pkg::FORMATS from a multi top's formats_o port (12-bit entries, zero padding after).
static std::vector<core::FpFormat> read_format_table(const uint32_t* words, size_t bits) {
  constexpr int kEntryBits = 12;
  std::vector<core::FpFormat> table;
  for (int i = 0; i < static_cast<int>(bits / kEntryBits); ++i) {
    const uint32_t d = bits_of(words, kEntryBits * i, kEntryBits);
    if (d == 0) break;  // padding beyond NUM_FORMATS
    table.push_back(format_from_fields((d >> 8) & 0xF, (d >> 3) & 0x1F, (d >> 1) & 3, d & 1, 0, false));
  }
  return table;
}

// The select that makes a vapr_cast_multi with `table` convert `format`, if any.
static std::optional<MultiModel::Select> select_in(const std::vector<core::FpFormat>& table,
                                                   const core::FpFormat& format) {
  for (size_t i = 0; i < table.size(); ++i) {
    core::FpFormat f = table[i];
    f.rounding = format.rounding;
    f.subnormals = format.subnormals;
    if (f == format)
      return MultiModel::Select{static_cast<int>(i), static_cast<int>(format.rounding),
                                format.subnormals == core::Subnormals::kFlush};
  }
  return std::nullopt;
}

MultiModel::MultiModel() : impl_(std::make_unique<Impl>()) {
  impl_->top.eval();
  table_ = read_format_table(impl_->top.formats_o.data(), sizeof(impl_->top.formats_o) * 8);
}
MultiModel::~MultiModel() = default;

std::optional<MultiModel::Select> MultiModel::select_for(const core::FpFormat& format) const {
  return select_in(table_, format);
}

// Drives the configurable unit over n operands, kLanes per eval; `op` 0 encodes, 1 decodes.
static void run_multi(Vvapr_verif_multi_top& top, const MultiModel::Select& select, uint8_t op, const uint32_t* in,
                      const uint32_t* random, uint32_t* out, size_t n) {
  top.fmt_sel_i = static_cast<uint8_t>(select.fmt_sel);
  top.rnd_mode_i = static_cast<uint8_t>(select.rounding);
  top.ftz_i = select.ftz;
  top.op_i = op;
  for (size_t i = 0; i < n; i += MultiModel::kLanes) {
    const size_t lanes = std::min<size_t>(MultiModel::kLanes, n - i);
    for (size_t l = 0; l < MultiModel::kLanes; ++l) {
      top.operand_i[l] = l < lanes ? in[i + l] : 0u;
      top.rand_i[l] = (random && l < lanes) ? random[i + l] : 0u;
    }
    top.eval();
    for (size_t l = 0; l < lanes; ++l) out[i + l] = top.result_o[l];
  }
}

void MultiModel::encode(const Select& select, const uint32_t* in, const uint32_t* random, uint32_t* out, size_t n) {
  run_multi(impl_->top, select, 0, in, random, out, n);
}

void MultiModel::decode(const Select& select, const uint32_t* in, uint32_t* out, size_t n) {
  run_multi(impl_->top, select, 1, in, nullptr, out, n);
}

// ---------------------------------------------------------------- WaveModel

struct WaveModel::Impl {
  VerilatedContext context;
  std::unique_ptr<Vvapr_verif_wave_top> top;
  VerilatedFstC trace;
};

WaveModel::WaveModel(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->context.traceEverOn(true);
  impl_->top = std::make_unique<Vvapr_verif_wave_top>(&impl_->context, "wave");
  impl_->top->trace(&impl_->trace, 99);
  impl_->trace.open(path.c_str());
  if (!impl_->trace.isOpen()) throw Error(fmt::format("cannot open waveform file '{}'", path));
  impl_->top->eval();
  table_ = read_format_table(impl_->top->formats_o.data(), sizeof(impl_->top->formats_o) * 8);
  impl_->trace.dump(0);
}

WaveModel::~WaveModel() { impl_->trace.close(); }

std::optional<MultiModel::Select> WaveModel::select_for(const core::FpFormat& format) const {
  return select_in(table_, format);
}

uint32_t WaveModel::convert(const MultiModel::Select& select, bool decode, uint32_t operand, uint32_t random) {
  Vvapr_verif_wave_top& top = *impl_->top;
  top.fmt_sel_i = static_cast<uint8_t>(select.fmt_sel);
  top.rnd_mode_i = static_cast<uint8_t>(select.rounding);
  top.ftz_i = select.ftz;
  top.op_i = decode;
  top.operand_i = operand;
  top.rand_i = random;
  top.eval();
  ++steps_;
  impl_->trace.dump(steps_ * 1000);  // one conversion a nanosecond (time unit ps)
  return top.result_o;
}

// ---------------------------------------------------------------- PipeModel

struct PipeModel::Impl {
  VerilatedContext context;
  std::unique_ptr<Vvapr_verif_pipe_top> top;
  std::unique_ptr<VerilatedFstC> trace;
  uint64_t time = 0;
  void dump() {
    if (trace) trace->dump(time);
  }
};

const std::array<PipeModel::UnitConfig, PipeModel::kUnits>& PipeModel::units() {
  static const std::array<UnitConfig, kUnits> configs = {{
      {core::parse_format("fp16"), false, 0, 0},
      {core::parse_format("e4m3fn"), false, 1, 1},
      {core::parse_format("e2m1fn:sr"), false, 2, 0},
      {core::parse_format("e5m2"), true, 3, 2},
      {core::parse_format("e5m2"), false, 3, 3},
  }};
  return configs;
}

PipeModel::PipeModel(std::string trace_path) : impl_(std::make_unique<Impl>()) {
  if (trace_path.empty()) {
    if (const char* env = std::getenv("VAPR_TRACE")) trace_path = env;
  }
  trace_path_ = trace_path;
  if (!trace_path_.empty()) impl_->context.traceEverOn(true);
  impl_->top = std::make_unique<Vvapr_verif_pipe_top>(&impl_->context, "pipe");
  if (!trace_path_.empty()) {
    impl_->trace = std::make_unique<VerilatedFstC>();
    impl_->top->trace(impl_->trace.get(), 99);
    impl_->trace->open(trace_path_.c_str());
    if (!impl_->trace->isOpen()) throw Error(fmt::format("cannot open trace file '{}'", trace_path_));
  }
  Vvapr_verif_pipe_top& top = *impl_->top;
  top.clk_i = 0;
  top.rst_ni = 1;
  top.flush_i = 0;
  top.in_valid_i = 0;
  top.out_ready_i = 0;
  top.eval();
}

PipeModel::~PipeModel() {
  if (impl_->trace) impl_->trace->close();
}

void PipeModel::reset() {
  Vvapr_verif_pipe_top& top = *impl_->top;
  top.rst_ni = 0;
  top.eval();
  impl_->dump();
  tick();
  tick();
  top.rst_ni = 1;
  top.eval();
}

void PipeModel::set_inputs(int unit, const Inputs& in) {
  Vvapr_verif_pipe_top& top = *impl_->top;
  top.operand_i[unit] = in.operand;
  top.rand_i[unit] = in.random;
  // 16-bit tag fields never straddle the wide port's 32-bit words.
  uint32_t& tags = top.tag_i[unit / 2];
  const int shift = 16 * (unit % 2);
  tags = (tags & ~(0xFFFFu << shift)) | (uint32_t{in.tag} << shift);
  const uint8_t bit = static_cast<uint8_t>(1u << unit);
  top.in_valid_i = static_cast<uint8_t>(in.in_valid ? (top.in_valid_i | bit) : (top.in_valid_i & ~bit));
  top.out_ready_i = static_cast<uint8_t>(in.out_ready ? (top.out_ready_i | bit) : (top.out_ready_i & ~bit));
}

void PipeModel::set_flush(bool flush) { impl_->top->flush_i = flush; }

PipeModel::Outputs PipeModel::outputs(int unit) {
  Vvapr_verif_pipe_top& top = *impl_->top;
  top.eval();
  Outputs o;
  o.in_ready = (top.in_ready_o >> unit) & 1;
  o.out_valid = (top.out_valid_o >> unit) & 1;
  o.busy = (top.busy_o >> unit) & 1;
  o.result = top.result_o[unit];
  o.tag = static_cast<uint16_t>(top.tag_o[unit / 2] >> (16 * (unit % 2)));
  return o;
}

void PipeModel::tick() {
  Vvapr_verif_pipe_top& top = *impl_->top;
  top.eval();
  impl_->time += 5;
  impl_->dump();
  top.clk_i = 1;
  top.eval();
  impl_->time += 5;
  impl_->dump();
  top.clk_i = 0;
  top.eval();
}

// ---------------------------------------------------------------- block tops

namespace {
// The block tops (vapr_verif_block_top, vapr_verif_nvfp4_top) share their clock, reset and
// handshake port names: idle inputs, one clock cycle, and two cycles of reset.
template <class Top>
void idle_block_top(Top& top) {
  top.clk_i = 0;
  top.rst_ni = 1;
  top.flush_i = 0;
  top.quant_valid_i = 0;
  top.quant_out_ready_i = 0;
  top.dequant_valid_i = 0;
  top.dequant_out_ready_i = 0;
  top.eval();
}
template <class Top>
void clock_block_top(Top& top) {
  top.eval();
  top.clk_i = 1;
  top.eval();
  top.clk_i = 0;
  top.eval();
}
template <class Top>
void reset_block_top(Top& top) {
  top.rst_ni = 0;
  top.eval();
  clock_block_top(top);
  clock_block_top(top);
  top.rst_ni = 1;
  top.eval();
}
}  // namespace

// ---------------------------------------------------------------- BlockModel

struct BlockModel::Impl {
  VerilatedContext context;
  std::unique_ptr<Vvapr_verif_block_top> top;
};

const std::array<BlockModel::UnitConfig, BlockModel::kUnits>& BlockModel::units() {
  static const std::array<UnitConfig, kUnits> configs = {{
      {core::kMxfp8E4M3, 2, 1},
      {core::kMxfp8E5M2, 1, 0},
      {core::kMxfp6E2M3, 2, 2},
      {core::kMxfp6E3M2, 0, 1},
      {core::kMxfp4, 2, 1},
  }};
  return configs;
}

BlockModel::BlockModel() : impl_(std::make_unique<Impl>()) {
  impl_->top = std::make_unique<Vvapr_verif_block_top>(&impl_->context, "block");
  idle_block_top(*impl_->top);
}

BlockModel::~BlockModel() = default;

void BlockModel::reset() { reset_block_top(*impl_->top); }

namespace {
uint8_t with_bit(uint8_t bits, int unit, bool on) {
  const uint8_t bit = static_cast<uint8_t>(1u << unit);
  return static_cast<uint8_t>(on ? (bits | bit) : (bits & ~bit));
}
}  // namespace

void BlockModel::set_quant_inputs(int unit, const QuantInputs& in) {
  Vvapr_verif_block_top& top = *impl_->top;
  for (int i = 0; i < kBlockSize; ++i) top.values_i[i] = in.values[i];
  top.quant_valid_i = with_bit(top.quant_valid_i, unit, in.in_valid);
  top.quant_out_ready_i = with_bit(top.quant_out_ready_i, unit, in.out_ready);
}

BlockModel::QuantOutputs BlockModel::quant_outputs(int unit) {
  Vvapr_verif_block_top& top = *impl_->top;
  top.eval();
  QuantOutputs o;
  o.in_ready = (top.quant_ready_o >> unit) & 1;
  o.out_valid = (top.quant_out_valid_o >> unit) & 1;
  o.busy = (top.quant_busy_o >> unit) & 1;
  // The unit's packed element stream, little-endian words; core reads the codes out of it.
  for (int b = 0; b < 32; ++b) o.packed[b] = static_cast<uint8_t>(top.codes_o[8 * unit + b / 4] >> (8 * (b % 4)));
  core::unpack_block_elements(o.packed.data(), kBlockSize, 0, units()[unit].format.element, o.codes.data());
  o.scale = static_cast<uint32_t>((top.scales_o >> (8 * unit)) & 0xFFu);
  return o;
}

void BlockModel::set_dequant_inputs(int unit, const DequantInputs& in) {
  Vvapr_verif_block_top& top = *impl_->top;
  // Packed by core as the tensor stores them (codes masked to the element's width).
  uint8_t bytes[32] = {};
  core::pack_block_elements(in.codes.data(), kBlockSize, 0, units()[unit].format.element, bytes);
  for (int w = 0; w < 8; ++w)
    top.codes_i[w] = static_cast<uint32_t>(bytes[4 * w]) | static_cast<uint32_t>(bytes[4 * w + 1]) << 8 |
                     static_cast<uint32_t>(bytes[4 * w + 2]) << 16 | static_cast<uint32_t>(bytes[4 * w + 3]) << 24;
  top.scale_i = static_cast<uint8_t>(in.scale);
  top.dequant_valid_i = with_bit(top.dequant_valid_i, unit, in.in_valid);
  top.dequant_out_ready_i = with_bit(top.dequant_out_ready_i, unit, in.out_ready);
}

BlockModel::DequantOutputs BlockModel::dequant_outputs(int unit) {
  Vvapr_verif_block_top& top = *impl_->top;
  top.eval();
  DequantOutputs o;
  o.in_ready = (top.dequant_ready_o >> unit) & 1;
  o.out_valid = (top.dequant_out_valid_o >> unit) & 1;
  o.busy = (top.dequant_busy_o >> unit) & 1;
  for (int i = 0; i < kBlockSize; ++i) o.values[i] = top.values_o[kBlockSize * unit + i];
  return o;
}

void BlockModel::set_flush(bool flush) { impl_->top->flush_i = flush; }

void BlockModel::tick() { clock_block_top(*impl_->top); }

namespace {
// Never-stalled streaming: one block offered a cycle, the sink always ready. `offer(b, in)`
// fills block b's inputs, `take(b, out)` stores result b; a unit that stops delivering is an
// RTL fault, reported rather than waited on forever.
template <class In, class Out, class Offer, class Set, class Get, class Take, class Model>
void stream_blocks(size_t blocks, int latency, Offer offer, Set set, Get get, Take take, Model& model) {
  In in;
  in.out_ready = true;
  size_t sent = 0, got = 0;
  const size_t cycle_limit = blocks + static_cast<size_t>(latency) + 4;
  for (size_t cycle = 0; got < blocks; ++cycle) {
    if (cycle > cycle_limit)
      throw Error(fmt::format("block unit delivered {} of {} blocks in {} cycles", got, blocks, cycle));
    in.in_valid = sent < blocks;
    if (in.in_valid) offer(sent, in);
    set(in);
    const Out out = get();
    if (out.out_valid) take(got++, out);
    if (in.in_valid && out.in_ready) ++sent;
    model.tick();
  }
  in.in_valid = false;
  set(in);
}
}  // namespace

void BlockModel::quantize(int unit, const uint32_t* values, size_t blocks, uint32_t* codes, uint32_t* scales) {
  stream_blocks<QuantInputs, QuantOutputs>(
      blocks, units()[unit].quant_regs,
      [&](size_t b, QuantInputs& in) { std::memcpy(in.values.data(), values + kBlockSize * b, sizeof(in.values)); },
      [&](const QuantInputs& in) { set_quant_inputs(unit, in); }, [&] { return quant_outputs(unit); },
      [&](size_t b, const QuantOutputs& out) {
        std::memcpy(codes + kBlockSize * b, out.codes.data(), sizeof(out.codes));
        scales[b] = out.scale;
      },
      *this);
}

void BlockModel::dequantize(int unit, const uint32_t* codes, const uint32_t* scales, size_t blocks, uint32_t* values) {
  stream_blocks<DequantInputs, DequantOutputs>(
      blocks, units()[unit].dequant_regs,
      [&](size_t b, DequantInputs& in) {
        std::memcpy(in.codes.data(), codes + kBlockSize * b, sizeof(in.codes));
        in.scale = scales[b];
      },
      [&](const DequantInputs& in) { set_dequant_inputs(unit, in); }, [&] { return dequant_outputs(unit); },
      [&](size_t b, const DequantOutputs& out) {
        std::memcpy(values + kBlockSize * b, out.values.data(), sizeof(out.values));
      },
      *this);
}

// ---------------------------------------------------------------- Nvfp4Model

struct Nvfp4Model::Impl {
  VerilatedContext context;
  std::unique_ptr<Vvapr_verif_nvfp4_top> top;
};

Nvfp4Model::Nvfp4Model() : impl_(std::make_unique<Impl>()) {
  impl_->top = std::make_unique<Vvapr_verif_nvfp4_top>(&impl_->context, "nvfp4");
  idle_block_top(*impl_->top);
}

Nvfp4Model::~Nvfp4Model() = default;

void Nvfp4Model::reset() { reset_block_top(*impl_->top); }

void Nvfp4Model::set_tensor_scale(uint32_t bits) { impl_->top->tensor_scale_i = bits; }

void Nvfp4Model::tick() { clock_block_top(*impl_->top); }

void Nvfp4Model::set_quant_inputs(const QuantInputs& in) {
  Vvapr_verif_nvfp4_top& top = *impl_->top;
  for (int i = 0; i < kBlockSize; ++i) top.values_i[i] = in.values[i];
  top.quant_valid_i = in.in_valid;
  top.quant_out_ready_i = in.out_ready;
}

Nvfp4Model::QuantOutputs Nvfp4Model::quant_outputs() {
  Vvapr_verif_nvfp4_top& top = *impl_->top;
  top.eval();
  QuantOutputs o;
  o.in_ready = top.quant_ready_o;
  o.out_valid = top.quant_out_valid_o;
  o.busy = top.quant_busy_o;
  for (int i = 0; i < kBlockSize; ++i) o.codes[i] = static_cast<uint32_t>((top.codes_o >> (4 * i)) & 0xFu);
  o.scale = top.scale_o;
  return o;
}

void Nvfp4Model::set_dequant_inputs(const DequantInputs& in) {
  Vvapr_verif_nvfp4_top& top = *impl_->top;
  uint64_t word = 0;
  for (int i = 0; i < kBlockSize; ++i) word |= static_cast<uint64_t>(in.codes[i] & 0xFu) << (4 * i);
  top.codes_i = word;
  top.scale_i = static_cast<uint8_t>(in.scale);
  top.dequant_valid_i = in.in_valid;
  top.dequant_out_ready_i = in.out_ready;
}

Nvfp4Model::DequantOutputs Nvfp4Model::dequant_outputs() {
  Vvapr_verif_nvfp4_top& top = *impl_->top;
  top.eval();
  DequantOutputs o;
  o.in_ready = top.dequant_ready_o;
  o.out_valid = top.dequant_out_valid_o;
  o.busy = top.dequant_busy_o;
  for (int i = 0; i < kBlockSize; ++i) o.values[i] = top.values_o[i];
  return o;
}

void Nvfp4Model::quantize(const uint32_t* values, size_t blocks, uint32_t* codes, uint32_t* scales) {
  stream_blocks<QuantInputs, QuantOutputs>(
      blocks, kLatency,
      [&](size_t b, QuantInputs& in) { std::memcpy(in.values.data(), values + kBlockSize * b, sizeof(in.values)); },
      [&](const QuantInputs& in) { set_quant_inputs(in); }, [&] { return quant_outputs(); },
      [&](size_t b, const QuantOutputs& out) {
        std::memcpy(codes + kBlockSize * b, out.codes.data(), sizeof(out.codes));
        scales[b] = out.scale;
      },
      *this);
}

void Nvfp4Model::dequantize(const uint32_t* codes, const uint32_t* scales, size_t blocks, uint32_t* values) {
  stream_blocks<DequantInputs, DequantOutputs>(
      blocks, kLatency,
      [&](size_t b, DequantInputs& in) {
        std::memcpy(in.codes.data(), codes + kBlockSize * b, sizeof(in.codes));
        in.scale = scales[b];
      },
      [&](const DequantInputs& in) { set_dequant_inputs(in); }, [&] { return dequant_outputs(); },
      [&](size_t b, const DequantOutputs& out) {
        std::memcpy(values + kBlockSize * b, out.values.data(), sizeof(out.values));
      },
      *this);
}

uint32_t Nvfp4Model::divide(uint32_t a, uint32_t b) {
  Vvapr_verif_nvfp4_top& top = *impl_->top;
  top.a_i = a;
  top.b_i = b;
  top.eval();
  return top.quotient_o;
}

uint32_t Nvfp4Model::multiply(uint32_t a, uint32_t b) {
  Vvapr_verif_nvfp4_top& top = *impl_->top;
  top.a_i = a;
  top.b_i = b;
  top.eval();
  return top.product_o;
}

// ---------------------------------------------------------------- BatchEncoder adapters

namespace {

// One slot of a fixed-format top (FixedModel or NoMantissaModel) as a BatchEncoder.
template <class Model>
class FixedRtlEncoder final : public verify::BatchEncoder {
 public:
  explicit FixedRtlEncoder(const core::FpFormat& format) {
    slot_ = model_.slot_of(format);
    if (slot_ < 0)
      throw Error(fmt::format("the fixed-format RTL tops have no unit for '{}'", core::format_name(format)));
  }
  void encode(const uint32_t* in, uint32_t* out, size_t n) override {
    constexpr size_t kBlock = 4096;
    const size_t slots = model_.slots().size();
    buffer_.resize(slots * kBlock);
    for (size_t i = 0; i < n; i += kBlock) {
      const size_t m = std::min(kBlock, n - i);
      model_.encode(in + i, nullptr, m, buffer_.data(), kBlock);
      std::memcpy(out + i, buffer_.data() + static_cast<size_t>(slot_) * kBlock, m * 4);
    }
  }

 private:
  Model model_;
  int slot_ = -1;
  std::vector<uint32_t> buffer_;
};

class MultiRtlEncoder final : public verify::BatchEncoder {
 public:
  explicit MultiRtlEncoder(const core::FpFormat& format) {
    const auto select = model_.select_for(format);
    if (!select) throw Error(fmt::format("vapr_cast_multi's table has no entry for '{}'", core::format_name(format)));
    select_ = *select;
  }
  void encode(const uint32_t* in, uint32_t* out, size_t n) override { model_.encode(select_, in, nullptr, out, n); }

 private:
  MultiModel model_;
  MultiModel::Select select_;
};

// Every slot of a fixed-format top in one pass (the model evaluates all slots anyway).
template <class Model>
class FixedTopGroup final : public verify::GroupEncoder {
 public:
  size_t outputs() const override { return model_.slots().size(); }
  void encode(const uint32_t* in, size_t n, const std::vector<uint8_t>&, uint32_t* out, size_t stride) override {
    model_.encode(in, nullptr, n, out, stride);
  }

 private:
  Model model_;
};

class MultiGroup final : public verify::GroupEncoder {
 public:
  explicit MultiGroup(std::vector<MultiModel::Select> selects) : selects_(std::move(selects)) {}
  size_t outputs() const override { return selects_.size(); }
  void encode(const uint32_t* in, size_t n, const std::vector<uint8_t>& wanted, uint32_t* out, size_t stride) override {
    for (size_t i = 0; i < selects_.size() && i < wanted.size(); ++i)
      if (wanted[i]) model_.encode(selects_[i], in, nullptr, out + i * stride, n);
  }

 private:
  MultiModel model_;
  std::vector<MultiModel::Select> selects_;
};

}  // namespace

verify::GroupFactory fixed_rtl_group() {
  return [] { return std::make_unique<FixedTopGroup<FixedModel>>(); };
}

verify::GroupFactory no_mantissa_rtl_group() {
  return [] { return std::make_unique<FixedTopGroup<NoMantissaModel>>(); };
}

verify::GroupFactory multi_rtl_group(std::vector<MultiModel::Select> selects) {
  return [selects = std::move(selects)] { return std::make_unique<MultiGroup>(selects); };
}

verify::EncoderFactory fixed_rtl_encoder(const core::FpFormat& format) {
  if (format.man_bits == 0) return [format] { return std::make_unique<FixedRtlEncoder<NoMantissaModel>>(format); };
  return [format] { return std::make_unique<FixedRtlEncoder<FixedModel>>(format); };
}

verify::EncoderFactory multi_rtl_encoder(const core::FpFormat& format) {
  return [format] { return std::make_unique<MultiRtlEncoder>(format); };
}

}  // namespace vapr::rtl
