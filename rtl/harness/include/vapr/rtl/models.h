// C++ harness around the Verilated RTL verification tops (rtl/verif/*.sv).
//
// The Verilated classes stay behind these wrappers, so users need no Verilator headers.
// Every wrapper owns its own VerilatedContext and model: a model is not thread-safe, so
// create one instance per thread. The fixed-format and multi-format wrappers read their
// format tables from the model's own output ports (slots_o, formats_o): the RTL's tables are
// the single source of which formats exist, and the harness cannot disagree with them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vapr/core/block_format.h"
#include "vapr/core/fp_format.h"
#include "vapr/verify/checks.h"
#include "vapr/verify/exhaustive.h"

namespace vapr::rtl {

/// vapr_verif_fixed_top: every fixed-format vapr_encode/vapr_decode (kLanes each), and one
/// vapr_pack/vapr_unpack per slot. One eval converts kLanes inputs into every slot.
class FixedModel {
 public:
  static constexpr int kLanes = 4;
  static constexpr int kPackLanes = 8;

  FixedModel();
  ~FixedModel();
  FixedModel(const FixedModel&) = delete;
  FixedModel& operator=(const FixedModel&) = delete;

  /// The format of each slot, as the RTL's SLOTS table defines it.
  const std::vector<core::FpFormat>& slots() const { return slots_; }
  /// The slot implementing `format` exactly, or -1.
  int slot_of(const core::FpFormat& format) const;

  /// out[slot * stride + i] = slot's code of FP32 bits in[i], for i < n and every slot.
  /// `random` holds one word per input for stochastic slots (null: zeros).
  void encode(const uint32_t* in, const uint32_t* random, size_t n, uint32_t* out, size_t stride);
  /// out[slot * stride + i] = FP32 bits of code in[i] (low bits used) in every slot.
  void decode(const uint32_t* in, size_t n, uint32_t* out, size_t stride);
  /// words[slot] = every slot's vapr_pack of values[0..k) (k = slot's lanes; values and
  /// random hold kPackLanes entries; random may be null).
  void pack(const uint32_t* values, const uint32_t* random, uint32_t* words);
  /// out[slot * kPackLanes + lane] = every slot's vapr_unpack of `word` (lanes >= k are zero).
  void unpack(uint32_t word, uint32_t* out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<core::FpFormat> slots_;
};

/// vapr_verif_m0_top: the no-mantissa formats (EkM0), kLanes vapr_encode_m0 and
/// vapr_decode_m0 per slot. Shaped as FixedModel, without packers: M = 0 formats stay out of
/// vapr_encode so that its verified and synthesised results are not disturbed.
class NoMantissaModel {
 public:
  static constexpr int kLanes = 4;

  NoMantissaModel();
  ~NoMantissaModel();
  NoMantissaModel(const NoMantissaModel&) = delete;
  NoMantissaModel& operator=(const NoMantissaModel&) = delete;

  /// The format of each slot, as the RTL's SLOTS table defines it.
  const std::vector<core::FpFormat>& slots() const { return slots_; }
  /// The slot implementing `format` exactly, or -1.
  int slot_of(const core::FpFormat& format) const;
  /// As FixedModel::encode / decode, for this top's slots.
  void encode(const uint32_t* in, const uint32_t* random, size_t n, uint32_t* out, size_t stride);
  void decode(const uint32_t* in, size_t n, uint32_t* out, size_t stride);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<core::FpFormat> slots_;
};

/// vapr_verif_multi_top: kLanes vapr_cast_multi units sharing one select.
class MultiModel {
 public:
  static constexpr int kLanes = 16;
  /// How the unit is told to convert one format.
  struct Select {
    int fmt_sel = 0;   ///< index into vapr_pkg::FORMATS
    int rounding = 0;  ///< vapr_pkg::RND_*
    bool ftz = false;
  };

  MultiModel();
  ~MultiModel();
  MultiModel(const MultiModel&) = delete;
  MultiModel& operator=(const MultiModel&) = delete;

  /// vapr_pkg::FORMATS as read from the model (rounding nearest-even, subnormals kept).
  const std::vector<core::FpFormat>& table() const { return table_; }
  /// The select that makes the unit convert `format` (first matching table entry), if any.
  std::optional<Select> select_for(const core::FpFormat& format) const;

  void encode(const Select& select, const uint32_t* in, const uint32_t* random, uint32_t* out, size_t n);
  void decode(const Select& select, const uint32_t* in, uint32_t* out, size_t n);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<core::FpFormat> table_;
};

/// One vapr_cast_multi lane (vapr_verif_multi_top with LANES = 1) writing an FST waveform:
/// each conversion is one time step (1 ns) with the select, operand and result on the ports,
/// so a waveform viewer shows the unit's internal signals for exactly the inputs given.
class WaveModel {
 public:
  /// Opens `path` for the waveform; throws vapr::Error when it cannot be written.
  explicit WaveModel(const std::string& path);
  ~WaveModel();
  WaveModel(const WaveModel&) = delete;
  WaveModel& operator=(const WaveModel&) = delete;

  const std::vector<core::FpFormat>& table() const { return table_; }
  std::optional<MultiModel::Select> select_for(const core::FpFormat& format) const;
  /// One conversion (`decode` false: FP32 bits to a code; true: a code to FP32 bits).
  uint32_t convert(const MultiModel::Select& select, bool decode, uint32_t operand, uint32_t random = 0);
  /// Conversions dumped so far.
  uint64_t steps() const { return steps_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<core::FpFormat> table_;
  uint64_t steps_ = 0;
};

/// vapr_verif_pipe_top: five vapr_cast_pipe units driven cycle by cycle; writes an FST
/// waveform when constructed with a path (or when the VAPR_TRACE environment variable names
/// one and the path is empty).
class PipeModel {
 public:
  static constexpr int kUnits = 5;
  struct UnitConfig {
    core::FpFormat format;
    bool decode = false;
    int num_pipe_regs = 0;
    int pipe_config = 0;  ///< vapr_cast_pipe's PipeConfig (3: RETIMED)
  };
  /// The configuration of each unit (mirrors vapr_verif_pipe_top's parameter arrays; the
  /// tests check the results against vapr::core, so a mismatch here fails them).
  static const std::array<UnitConfig, kUnits>& units();

  struct Inputs {
    uint32_t operand = 0;
    uint32_t random = 0;
    uint16_t tag = 0;
    bool in_valid = false;
    bool out_ready = false;
  };
  struct Outputs {
    bool in_ready = false;
    bool out_valid = false;
    bool busy = false;
    uint32_t result = 0;
    uint16_t tag = 0;
  };

  explicit PipeModel(std::string trace_path = {});
  ~PipeModel();
  PipeModel(const PipeModel&) = delete;
  PipeModel& operator=(const PipeModel&) = delete;

  /// Path of the waveform being written, empty when not tracing.
  const std::string& trace_path() const { return trace_path_; }
  /// Applies reset for two cycles.
  void reset();
  /// Sets unit `unit`'s inputs for the current cycle (clock low).
  void set_inputs(int unit, const Inputs& in);
  void set_flush(bool flush);
  /// Settles the combinational logic and returns unit `unit`'s outputs for this cycle.
  Outputs outputs(int unit);
  /// Rising edge: the transfers the current outputs show take place; then the next cycle.
  void tick();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string trace_path_;
};

/// vapr_verif_block_top: one vapr_block_quant and one vapr_block_dequant per OCP MX element
/// format (BlockSize kBlockSize). Streaming calls push one block a cycle, never stalled;
/// the cycle-level calls drive one unit's handshake for the back-pressure tests.
class BlockModel {
 public:
  static constexpr int kUnits = 5;
  static constexpr int kBlockSize = 32;
  struct UnitConfig {
    core::BlockFormat format;
    int quant_regs = 0;    ///< vapr_block_quant's NumPipeRegs
    int dequant_regs = 0;  ///< vapr_block_dequant's NumPipeRegs
  };
  /// The configuration of each unit (mirrors vapr_verif_block_top's parameter arrays; the
  /// tests check the results against vapr::core, so a mismatch here fails them).
  static const std::array<UnitConfig, kUnits>& units();

  using Block = std::array<uint32_t, kBlockSize>;
  struct QuantInputs {
    Block values{};  ///< FP32 bit patterns
    bool in_valid = false;
    bool out_ready = false;
  };
  struct QuantOutputs {
    bool in_ready = false;
    bool out_valid = false;
    bool busy = false;
    Block codes{};  ///< element codes, unpacked from the port
    uint32_t scale = 0;
    std::array<uint8_t, 32> packed{};  ///< codes_o as bytes (the first 4 * width are used)
  };
  struct DequantInputs {
    Block codes{};
    uint32_t scale = 0;
    bool in_valid = false;
    bool out_ready = false;
  };
  struct DequantOutputs {
    bool in_ready = false;
    bool out_valid = false;
    bool busy = false;
    Block values{};
  };

  BlockModel();
  ~BlockModel();
  BlockModel(const BlockModel&) = delete;
  BlockModel& operator=(const BlockModel&) = delete;

  /// Applies reset for two cycles.
  void reset();
  /// Streams blocks values[32*b ..] through unit `unit`'s quantiser: codes[32*b + i] and
  /// scales[b] for b < blocks.
  void quantize(int unit, const uint32_t* values, size_t blocks, uint32_t* codes, uint32_t* scales);
  /// Streams blocks through unit `unit`'s dequantiser: values[32*b + i] (FP32 bits).
  void dequantize(int unit, const uint32_t* codes, const uint32_t* scales, size_t blocks, uint32_t* values);

  /// Cycle-level access (clock low): set a unit's inputs, read its settled outputs, tick.
  /// The units share their data inputs, so drive one unit at a time.
  void set_quant_inputs(int unit, const QuantInputs& in);
  QuantOutputs quant_outputs(int unit);
  void set_dequant_inputs(int unit, const DequantInputs& in);
  DequantOutputs dequant_outputs(int unit);
  void set_flush(bool flush);
  void tick();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// vapr_verif_nvfp4_top: the NVFP4 quantiser and dequantiser (16 elements a block, one
/// pipeline register each) and the FP32 divider and multiplier they are built from.
class Nvfp4Model {
 public:
  static constexpr int kBlockSize = 16;
  static constexpr int kLatency = 1;  ///< each unit's NumPipeRegs in the top
  using Block = std::array<uint32_t, kBlockSize>;
  struct QuantInputs {
    Block values{};  ///< FP32 bit patterns
    bool in_valid = false;
    bool out_ready = false;
  };
  struct QuantOutputs {
    bool in_ready = false;
    bool out_valid = false;
    bool busy = false;
    Block codes{};
    uint32_t scale = 0;
  };
  struct DequantInputs {
    Block codes{};
    uint32_t scale = 0;
    bool in_valid = false;
    bool out_ready = false;
  };
  struct DequantOutputs {
    bool in_ready = false;
    bool out_valid = false;
    bool busy = false;
    Block values{};  ///< FP32 bit patterns
  };

  Nvfp4Model();
  ~Nvfp4Model();
  Nvfp4Model(const Nvfp4Model&) = delete;
  Nvfp4Model& operator=(const Nvfp4Model&) = delete;

  /// Applies reset for two cycles.
  void reset();
  /// The tensor scale both units use (FP32 bits).
  void set_tensor_scale(uint32_t bits);
  /// Streams blocks values[16*b ..] through the quantiser: codes[16*b + i], scales[b].
  void quantize(const uint32_t* values, size_t blocks, uint32_t* codes, uint32_t* scales);
  /// Streams blocks through the dequantiser: values[16*b + i] (FP32 bits).
  void dequantize(const uint32_t* codes, const uint32_t* scales, size_t blocks, uint32_t* values);
  /// The bare vapr_fp32_div and vapr_fp32_mul: a / b and a * b as FP32 bits.
  uint32_t divide(uint32_t a, uint32_t b);
  uint32_t multiply(uint32_t a, uint32_t b);

  /// Cycle-level access (clock low): set a unit's inputs, read its settled outputs, tick.
  void set_quant_inputs(const QuantInputs& in);
  QuantOutputs quant_outputs();
  void set_dequant_inputs(const DequantInputs& in);
  DequantOutputs dequant_outputs();
  void tick();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The fixed-format top's encoders as one verify::GroupEncoder: output s is slot s.
verify::GroupFactory fixed_rtl_group();
/// The no-mantissa top's encoders as one verify::GroupEncoder: output s is slot s.
verify::GroupFactory no_mantissa_rtl_group();
/// vapr_cast_multi re-selected per output: output i converts as selects[i] (only the outputs
/// a pass wants are converted).
verify::GroupFactory multi_rtl_group(std::vector<MultiModel::Select> selects);

/// A verify::BatchEncoder that runs the fixed-format RTL slot of `format` (NoMantissaModel's
/// for M = 0, FixedModel's otherwise; throws vapr::Error when the top has no such slot).
verify::EncoderFactory fixed_rtl_encoder(const core::FpFormat& format);
/// A verify::BatchEncoder that runs vapr_cast_multi configured for `format` (throws when the
/// table cannot express it).
verify::EncoderFactory multi_rtl_encoder(const core::FpFormat& format);

}  // namespace vapr::rtl
