// The committed reference vectors of the block formats (tests/core/data/block_reference.txt.gz,
// made by scripts/block_reference/make_block_reference.py from ml_dtypes, numpy and CUDA's
// host conversions), parsed once. Line formats are in the script's docstring.
#pragma once

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "vapr/core/document.h"

namespace vapr::core::testing {

struct BlockVector {
  std::string format;            // kBlockFormats name (MX lines) or "nvfp4"
  uint32_t tensor_scale = 0;     // FP32 bits (NVFP4 lines)
  std::vector<uint32_t> inputs;  // FP32 bits
  uint32_t scale = 0;
  std::vector<uint32_t> codes;
};

struct ElementVector {
  std::string format;
  int scale_exp = 0;
  uint32_t input = 0;
  uint32_t code = 0;
};

struct BlockReference {
  std::vector<std::pair<uint32_t, uint32_t>> e8m0_decode;   // code, FP32 bits
  std::vector<std::pair<uint32_t, uint32_t>> e8m0_nearest;  // FP32 bits, code
  std::vector<std::vector<uint32_t>> e8m0_cuda;             // bits, rz, rz sat, rp, rp sat
  std::vector<ElementVector> elements;
  std::vector<BlockVector> mx_blocks;
  std::vector<BlockVector> nvfp4_blocks;
};

inline uint32_t hex(std::istringstream& in) {
  std::string word;
  in >> word;
  return static_cast<uint32_t>(std::stoul(word, nullptr, 16));
}

inline const BlockReference& block_reference() {
  static const BlockReference ref = [] {
    BlockReference r;
    std::istringstream file(read_text_file(VAPR_SOURCE_DIR "/tests/core/data/block_reference.txt.gz"));
    std::string line;
    while (std::getline(file, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream in(line);
      std::string kind;
      in >> kind;
      if (kind == "d" || kind == "n") {
        const uint32_t a = hex(in);
        const uint32_t b = hex(in);
        (kind == "d" ? r.e8m0_decode : r.e8m0_nearest).emplace_back(a, b);
      } else if (kind == "c") {
        std::vector<uint32_t> row;
        for (int i = 0; i < 5; ++i) row.push_back(hex(in));
        r.e8m0_cuda.push_back(row);
      } else if (kind == "x") {
        ElementVector v;
        in >> v.format >> v.scale_exp;
        v.input = hex(in);
        v.code = hex(in);
        r.elements.push_back(v);
      } else if (kind == "m" || kind == "v") {
        BlockVector v;
        if (kind == "m") {
          in >> v.format;
        } else {
          v.format = "nvfp4";
          v.tensor_scale = hex(in);
        }
        int n = 0;
        in >> n;
        for (int i = 0; i < n; ++i) v.inputs.push_back(hex(in));
        v.scale = hex(in);
        for (int i = 0; i < n; ++i) v.codes.push_back(hex(in));
        (kind == "m" ? r.mx_blocks : r.nvfp4_blocks).push_back(v);
      }
    }
    return r;
  }();
  return ref;
}

}  // namespace vapr::core::testing
