// `vapr encode-file`: convert a raw FP32 tensor dump into a format's codes (one uint32 per
// value, or packed 32-bit words as the planner stores them), or decode codes back to FP32.
// Used to replay tensors dumped from planner runs and to feed outside references (ml_dtypes).
#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"

namespace vapr::cli {
namespace {

struct EncodeFileOptions {
  std::string format;
  std::string input;
  std::string output;
  bool packed = false;
  bool decode = false;
  std::string random_file;
};

std::vector<uint32_t> read_words(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw ConfigError(fmt::format("{}: cannot open {}", path, what));
  const std::streamsize size = in.tellg();
  if (size % 4 != 0)
    throw ConfigError(fmt::format("{}: {} bytes is not a whole number of 32-bit words (truncated?)", path, size));
  std::vector<uint32_t> words(static_cast<size_t>(size / 4));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(words.data()), size);
  if (!in) throw ConfigError(fmt::format("{}: read failed", path));
  return words;
}

void write_words(const std::string& path, const std::vector<uint32_t>& words) {
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(words.data()), words.size() * 4));
}

void run(const EncodeFileOptions& o) {
  const core::FpFormat format = core::parse_format(o.format);
  const std::vector<uint32_t> in = read_words(o.input, "input");
  std::vector<uint32_t> out;
  if (o.decode) {
    if (o.packed) throw ConfigError("--decode reads one code per uint32; --packed applies to encoding");
    out.resize(in.size());
    // A code with bits above the format's width is not a code of it: an error, not a mask.
    const uint32_t width_mask = format.width() == 32 ? 0xFFFFFFFFu : (1u << format.width()) - 1u;
    for (size_t i = 0; i < in.size(); ++i) {
      if ((in[i] & ~width_mask) != 0)
        throw ConfigError(
            fmt::format("{}: word {} is 0x{:x}, not a {}-bit code of {}", o.input, i, in[i], format.width(), o.format));
      out[i] = core::fpn_to_fp32(in[i], format);
    }
  } else {
    std::vector<uint32_t> random;
    if (!o.random_file.empty()) {
      random = read_words(o.random_file, "random words");
      if (random.size() != in.size())
        throw ConfigError(fmt::format("{}: {} random words for {} values", o.random_file, random.size(), in.size()));
    } else if (format.rounding == core::Rounding::kStochastic) {
      throw ConfigError(fmt::format("format '{}' rounds stochastically: pass --random-file", o.format));
    }
    std::vector<uint32_t> codes(in.size());
    for (size_t i = 0; i < in.size(); ++i) codes[i] = core::fp32_to_fpn(in[i], format, random.empty() ? 0u : random[i]);
    if (o.packed) {
      out.resize(core::packed_word_count(codes.size(), format));
      core::pack_codes(codes.data(), codes.size(), format, out.data());
    } else {
      out = std::move(codes);
    }
  }
  write_words(o.output, out);
  std::fprintf(stderr, "%zu values -> %s (%zu bytes)\n", in.size(), o.output.c_str(), out.size() * 4);
}

}  // namespace

void add_encode_file_command(CLI::App& app) {
  auto o = std::make_shared<EncodeFileOptions>();
  auto* cmd = app.add_subcommand("encode-file",
                                 "Encode a raw little-endian FP32 file into codes (uint32 each, or --packed words)");
  cmd->add_option("-f,--format", o->format, "Target format, e.g. e4m3fn or E3M2:rtz")->required();
  cmd->add_option("input", o->input, "Raw FP32 values (little-endian), or codes with --decode")->required();
  cmd->add_option("output", o->output, "Output file, written atomically")->required();
  cmd->add_flag("--packed", o->packed, "Write packed 32-bit words (floor(32/width) codes each, lane 0 lowest)");
  cmd->add_flag("--decode", o->decode, "Decode uint32 codes back to FP32 instead");
  cmd->add_option("--random-file", o->random_file, "One uint32 random word per value, for :sr formats");
  cmd->callback([o] { run(*o); });
}
VAPR_REGISTER_COMMAND(70, add_encode_file_command);

}  // namespace vapr::cli
