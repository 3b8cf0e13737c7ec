// The vapr RTL units the flow synthesises, and how a unit plus a format becomes a SynthJob:
// which files to read, which top module, which parameter values (rtl/vapr_pkg.sv encodings).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vapr/core/fp_format.h"
#include "vapr/synth/flow.h"

namespace vapr::synth {

enum class UnitKind {
  kEncode,        ///< vapr_encode: FP32 -> FPn, combinational
  kDecode,        ///< vapr_decode: FPn -> FP32, combinational
  kPack,          ///< vapr_pack: lanes of FPn codes -> one 32-bit word
  kUnpack,        ///< vapr_unpack: one 32-bit word -> lanes of FPn codes
  kPipe,          ///< vapr_cast_pipe: encode or decode behind valid/ready, NumPipeRegs registers
  kMulti,         ///< vapr_cast_multi: one runtime-configurable unit, every format, both directions
  kBlockQuant,    ///< vapr_block_quant: an FP32 block of 32 -> OCP MX block (format = element)
  kBlockDequant,  ///< vapr_block_dequant: an OCP MX block of 32 -> FP32
  kNvfp4Quant,    ///< vapr_nvfp4_quant: an FP32 block of 16 -> NVFP4 block (format ignored)
  kNvfp4Dequant,  ///< vapr_nvfp4_dequant: an NVFP4 block of 16 -> FP32
};

inline constexpr std::string_view kUnitNames[] = {"encode",      "decode",       "pack",        "unpack",
                                                  "pipe",        "multi",        "block-quant", "block-dequant",
                                                  "nvfp4-quant", "nvfp4-dequant"};
/// The block size the OCP MX block units are synthesised at (OCP MX fixes it).
inline constexpr int kSynthBlockSize = 32;
/// NVFP4's block size.
inline constexpr int kSynthNvfp4BlockSize = 16;

/// A block unit (OCP MX or NVFP4): clocked when it has registers, one block a cycle.
constexpr bool is_block_unit(UnitKind kind) {
  return kind == UnitKind::kBlockQuant || kind == UnitKind::kBlockDequant || kind == UnitKind::kNvfp4Quant ||
         kind == UnitKind::kNvfp4Dequant;
}
/// Values one block unit converts a cycle (its block size); 1 for the element units.
constexpr int values_per_cycle(UnitKind kind) {
  if (kind == UnitKind::kNvfp4Quant || kind == UnitKind::kNvfp4Dequant) return kSynthNvfp4BlockSize;
  return is_block_unit(kind) ? kSynthBlockSize : 1;
}

std::string_view unit_name(UnitKind kind);
/// Parses "encode", "decode", ...; throws vapr::ConfigError listing the names.
UnitKind parse_unit(std::string_view text);

struct UnitSpec {
  UnitKind kind = UnitKind::kEncode;
  core::FpFormat format;  ///< the unit's format (not used by kMulti)
  int num_pipe_regs = 0;  ///< kPipe and the block units
  bool decode = false;    ///< kPipe: Direction 1 (FPn -> FP32) instead of encode
  /// kPipe: PipeConfig 3 (RETIMED, one shift register before the datapath) synthesised with
  /// register retiming, instead of PipeConfig 2 (DISTRIBUTED) left where the RTL puts it.
  bool retimed = false;
};

/// The RTL files a unit reads, in order (vapr_pkg.sv first); throws vapr::ConfigError naming
/// a missing file under `rtl_dir`.
std::vector<std::filesystem::path> unit_sources(UnitKind kind, const std::filesystem::path& rtl_dir);

/// A job for `spec` on `library` at `target_ps`, labelled "<lib>-<unit>-<format>[-pN]".
/// Registered units get clock port clk_i; timing overheads are left at zero for the caller.
SynthJob make_unit_job(const UnitSpec& spec, const CellLibrary& library, double target_ps,
                       const std::filesystem::path& rtl_dir);

/// The build's rtl/ folder.
std::filesystem::path default_rtl_dir();

}  // namespace vapr::synth
