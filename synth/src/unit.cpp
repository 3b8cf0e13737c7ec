// Maps vapr units and formats onto the RTL's top modules and parameters (rtl/*.sv headers).
#include "vapr/synth/unit.h"

#include <fmt/format.h>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

#ifndef VAPR_RTL_DIR
#define VAPR_RTL_DIR "rtl"
#endif

namespace vapr::synth {
namespace fs = std::filesystem;

std::string_view unit_name(UnitKind kind) { return kUnitNames[static_cast<int>(kind)]; }

UnitKind parse_unit(std::string_view text) {
  for (int i = 0; i < static_cast<int>(std::size(kUnitNames)); ++i)
    if (text == kUnitNames[i]) return static_cast<UnitKind>(i);
  throw ConfigError(fmt::format(
      "unit '{}' is not known; expected encode, decode, pack, unpack, pipe, multi, block-quant, block-dequant, "
      "nvfp4-quant or nvfp4-dequant",
      text));
}

fs::path default_rtl_dir() { return VAPR_RTL_DIR; }

namespace {

std::vector<std::string> files_of(UnitKind kind) {
  switch (kind) {
    case UnitKind::kEncode: return {"vapr_pkg.sv", "vapr_encode.sv"};
    case UnitKind::kDecode: return {"vapr_pkg.sv", "vapr_decode.sv"};
    case UnitKind::kPack: return {"vapr_pkg.sv", "vapr_encode.sv", "vapr_pack.sv"};
    case UnitKind::kUnpack: return {"vapr_pkg.sv", "vapr_decode.sv", "vapr_unpack.sv"};
    case UnitKind::kPipe:
      return {"vapr_pkg.sv", "vapr_encode.sv", "vapr_decode.sv", "vapr_pipe_stage.sv", "vapr_cast_pipe.sv"};
    case UnitKind::kMulti: return {"vapr_pkg.sv", "vapr_cast_multi.sv"};
    case UnitKind::kBlockQuant: return {"vapr_pkg.sv", "vapr_encode.sv", "vapr_pipe_stage.sv", "vapr_block_quant.sv"};
    case UnitKind::kBlockDequant:
      return {"vapr_pkg.sv", "vapr_decode.sv", "vapr_pipe_stage.sv", "vapr_block_dequant.sv"};
    case UnitKind::kNvfp4Quant:
      return {"vapr_pkg.sv",        "vapr_encode.sv",         "vapr_decode.sv",     "vapr_pipe_stage.sv",
              "vapr_pipe_chain.sv", "vapr_fp32_normalise.sv", "vapr_fp32_round.sv", "vapr_fp32_div.sv",
              "vapr_fp32_mul.sv",   "vapr_nvfp4_quant.sv"};
    case UnitKind::kNvfp4Dequant:
      return {"vapr_pkg.sv",        "vapr_decode.sv",         "vapr_pipe_stage.sv",
              "vapr_pipe_chain.sv", "vapr_fp32_normalise.sv", "vapr_fp32_round.sv",
              "vapr_fp32_mul.sv",   "vapr_nvfp4_dequant.sv"};
  }
  return {};
}

const char* top_of(UnitKind kind) {
  switch (kind) {
    case UnitKind::kEncode: return "vapr_encode";
    case UnitKind::kDecode: return "vapr_decode";
    case UnitKind::kPack: return "vapr_pack";
    case UnitKind::kUnpack: return "vapr_unpack";
    case UnitKind::kPipe: return "vapr_cast_pipe";
    case UnitKind::kMulti: return "vapr_cast_multi";
    case UnitKind::kBlockQuant: return "vapr_block_quant";
    case UnitKind::kBlockDequant: return "vapr_block_dequant";
    case UnitKind::kNvfp4Quant: return "vapr_nvfp4_quant";
    case UnitKind::kNvfp4Dequant: return "vapr_nvfp4_dequant";
  }
  return "";
}

std::string specials_code(core::Specials s) {
  switch (s) {
    case core::Specials::kIeee: return "0";     // vapr_pkg::SPECIALS_IEEE
    case core::Specials::kNanOnly: return "1";  // SPECIALS_NANONLY
    case core::Specials::kFinite: return "2";   // SPECIALS_FINITE
  }
  return "0";
}
std::string rounding_code(core::Rounding r) {
  switch (r) {
    case core::Rounding::kNearestEven: return "0";  // vapr_pkg::RND_RNE
    case core::Rounding::kTowardZero: return "1";   // RND_RTZ
    case core::Rounding::kStochastic: return "2";   // RND_SR
  }
  return "0";
}

std::vector<std::pair<std::string, std::string>> format_params(const core::FpFormat& f, bool full) {
  // The M = 0 units (vapr_encode_m0 / vapr_decode_m0) have no ManBits parameter.
  std::vector<std::pair<std::string, std::string>> p = {{"ExpBits", std::to_string(f.exp_bits)}};
  if (f.man_bits > 0) p.emplace_back("ManBits", std::to_string(f.man_bits));
  p.emplace_back("Specials", specials_code(f.specials));
  if (full) {
    p.emplace_back("Saturate", f.overflow == core::Overflow::kSaturate ? "1" : "0");
    p.emplace_back("Rounding", rounding_code(f.rounding));
    p.emplace_back("FlushSubnormals", f.subnormals == core::Subnormals::kFlush ? "1" : "0");
  }
  return p;
}

}  // namespace

namespace {

// `names` in `rtl_dir`, each checked to exist.
std::vector<fs::path> existing_sources(UnitKind kind, const std::vector<std::string>& names, const fs::path& rtl_dir) {
  std::vector<fs::path> out;
  for (const std::string& name : names) {
    const fs::path p = rtl_dir / name;
    if (!fs::is_regular_file(p))
      throw ConfigError(fmt::format("unit {}: RTL file {} not found (set --rtl-dir)", unit_name(kind), p.string()));
    out.push_back(p);
  }
  return out;
}

}  // namespace

std::vector<fs::path> unit_sources(UnitKind kind, const fs::path& rtl_dir) {
  return existing_sources(kind, files_of(kind), rtl_dir);
}

SynthJob make_unit_job(const UnitSpec& spec, const CellLibrary& library, double target_ps, const fs::path& rtl_dir) {
  const bool nvfp4 = spec.kind == UnitKind::kNvfp4Quant || spec.kind == UnitKind::kNvfp4Dequant;
  if (spec.kind != UnitKind::kMulti && !nvfp4) {
    if (const char* why = spec.format.invalid_reason())
      throw ConfigError(fmt::format("format {}: {}", core::format_name(spec.format), why));
    // M = 0 has its own encoder and decoder (vapr_encode_m0 / vapr_decode_m0); the units built
    // from vapr_encode / vapr_decode need 1 <= ManBits <= 23.
    if (spec.format.man_bits < 1 && spec.kind != UnitKind::kEncode && spec.kind != UnitKind::kDecode)
      throw ConfigError(fmt::format("format {}: an M = 0 format has an encode and a decode unit only",
                                    core::format_name(spec.format)));
  }
  SynthJob job;
  if (spec.kind != UnitKind::kMulti && !nvfp4 && spec.format.man_bits == 0) {
    job.top = spec.kind == UnitKind::kEncode ? "vapr_encode_m0" : "vapr_decode_m0";
    job.sources = existing_sources(spec.kind, {"vapr_pkg.sv", job.top + ".sv"}, rtl_dir);
  } else {
    job.top = top_of(spec.kind);
    job.sources = unit_sources(spec.kind, rtl_dir);
  }
  job.library = library;
  job.target_ps = target_ps;
  std::string what;
  switch (spec.kind) {
    case UnitKind::kEncode:
    case UnitKind::kPack:
    case UnitKind::kPipe:
      job.parameters = format_params(spec.format, true);
      what = core::format_name(spec.format);
      break;
    case UnitKind::kDecode:
    case UnitKind::kUnpack:
      job.parameters = format_params(spec.format, false);
      what = core::format_name(spec.format);
      break;
    case UnitKind::kMulti:  // no parameters: every vapr_pkg::FORMATS entry, both directions
      what = "all";
      break;
    case UnitKind::kBlockQuant:
    case UnitKind::kBlockDequant:
      // The element format; the units always round to nearest-even and saturate (OCP MX).
      if (spec.format.exp_bits > 7)
        throw ConfigError(fmt::format("format {}: the block units take elements of at most 7 exponent bits",
                                      core::format_name(spec.format)));
      // vapr_block_dequant's exactness condition (its header): the element's smallest value
      // times the smallest scale, 2^-127, must be an FP32 value.
      if (spec.kind == UnitKind::kBlockDequant && spec.format.bias() + spec.format.man_bits > 23)
        throw ConfigError(
            fmt::format("format {}: its smallest value times 2^-127 is below FP32; the block "
                        "dequantiser does not round",
                        core::format_name(spec.format)));
      job.parameters = format_params(spec.format, false);
      job.parameters.emplace_back("BlockSize", std::to_string(kSynthBlockSize));
      job.parameters.emplace_back("NumPipeRegs", std::to_string(spec.num_pipe_regs));
      what = core::format_name(spec.format);
      break;
    case UnitKind::kNvfp4Quant:
    case UnitKind::kNvfp4Dequant:  // one format: E2M1 elements, E4M3 scales, an FP32 tensor scale
      job.parameters = {{"BlockSize", std::to_string(kSynthNvfp4BlockSize)},
                        {"NumPipeRegs", std::to_string(spec.num_pipe_regs)}};
      what = "nvfp4";
      break;
  }
  if (spec.kind == UnitKind::kPipe) {
    // PipeConfig 2 (DISTRIBUTED): half the registers before the datapath, the rest after;
    // PipeConfig 3 (RETIMED): all before it, for ABC to move into it.
    job.parameters.emplace_back("Direction", spec.decode ? "1" : "0");
    job.parameters.emplace_back("PipeConfig", spec.retimed ? "3" : "2");
    if (spec.retimed) job.retime_enable = "in_ready_o";
    what += spec.decode ? "-dec" : "-enc";
    if (spec.retimed) what += "-rt";
  }
  const bool block = is_block_unit(spec.kind);
  if (spec.kind == UnitKind::kPipe) job.parameters.emplace_back("NumPipeRegs", std::to_string(spec.num_pipe_regs));
  if (spec.kind == UnitKind::kPipe || (block && spec.num_pipe_regs > 0)) job.clock_port = "clk_i";
  for (char& c : what)
    if (c == ':') c = '_';
  job.label = fmt::format("{}-{}-{}", library.name, unit_name(spec.kind), what);
  if (spec.kind == UnitKind::kPipe || block) job.label += fmt::format("-p{}", spec.num_pipe_regs);
  job.label += fmt::format("-{:.0f}ps", target_ps);
  return job;
}

}  // namespace vapr::synth
