// The three libraries vapr reports on, and unpacking their .lib.gz files for Yosys and ABC.
#include "vapr/synth/cell_library.h"

#include <fmt/format.h>

#include <cstdlib>
#include <system_error>

#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"

#ifndef VAPR_OSU018_LIB
#define VAPR_OSU018_LIB "/usr/share/qflow/tech/osu018/osu018_stdcells.lib"
#endif

namespace vapr::synth {
namespace fs = std::filesystem;

LibrarySettings default_library_settings() { return LibrarySettings{VAPR_OSU018_LIB, vapr::data_dir() / "liberty"}; }

namespace {

// Driving cells are each library's 2x (OSU, ASAP7) or 1x (Nangate) buffer; every output drives
// two minimum inverter inputs, from each Liberty file's INV input capacitance (OSU INVX1
// 0.00932 pF, Nangate INV_X1 1.70 fF, ASAP7 INVx1 0.620 fF), so ports see a realistic
// neighbour rather than an ideal one.
CellLibrary osu018(const LibrarySettings& s) {
  return CellLibrary{"osu018",     "OSU 0.18 um (qflow-tech-osu018, osu018_stdcells.lib, typical)",
                     s.osu018_lib, s.osu018_lib,
                     180,          1000,
                     "BUFX2",      "Y",
                     0.01865,      "pF"};
}
CellLibrary nangate45(const LibrarySettings& s) {
  const fs::path lib = s.liberty_dir / "nangate45_typ.lib.gz";
  return CellLibrary{"nangate45", "Nangate FreePDK45 open cell library (nangate45_typ.lib, typical)",
                     lib,         lib,
                     45,          1000,
                     "BUF_X1",    "Z",
                     3.40,        "fF"};
}
CellLibrary asap7(const LibrarySettings& s) {
  return CellLibrary{"asap7",
                     "ASAP7 7 nm predictive, RVT, TT 0.7 V 25 C (asap7sc7p5t SIMPLE+INVBUF merged, SEQ 220123)",
                     s.liberty_dir / "asap7sc7p5t_SIMPLE_INVBUF_RVT_TT_merged.lib.gz",
                     s.liberty_dir / "asap7sc7p5t_SEQ_RVT_TT_nldm_220123.lib.gz",
                     7,
                     1,
                     "BUFx2_ASAP7_75t_R",
                     "Y",
                     1.24,
                     "fF"};
}

bool files_exist(const CellLibrary& lib) {
  std::error_code ec;
  return !lib.comb_lib.empty() && fs::is_regular_file(lib.comb_lib, ec) && fs::is_regular_file(lib.seq_lib, ec);
}

}  // namespace

std::vector<CellLibrary> available_libraries(const LibrarySettings& settings) {
  std::vector<CellLibrary> out;
  for (const CellLibrary& lib : {osu018(settings), nangate45(settings), asap7(settings)})
    if (files_exist(lib)) out.push_back(lib);
  return out;
}

CellLibrary find_library(const LibrarySettings& settings, const std::string& name) {
  for (const CellLibrary& lib : {osu018(settings), nangate45(settings), asap7(settings)}) {
    if (lib.name != name) continue;
    if (!files_exist(lib))
      throw ConfigError(
          fmt::format("library '{}': Liberty file {} or {} not found (set "
                      "--liberty-dir or --osu-lib)",
                      name, lib.comb_lib.string(), lib.seq_lib.string()));
    return lib;
  }
  throw ConfigError(fmt::format("library '{}' is not known; expected osu018, nangate45 or asap7", name));
}

namespace {

fs::path unpacked(const fs::path& source, const fs::path& dir) {
  if (source.extension() != ".gz") return source;
  const fs::path target = dir / source.stem();
  std::error_code ec;
  if (fs::exists(target, ec) && fs::last_write_time(target) >= fs::last_write_time(source)) return target;
  fs::create_directories(dir);
  const fs::path tmp = target.string() + ".tmp";
  const std::string cmd = fmt::format("gzip -dc '{}' > '{}'", source.string(), tmp.string());
  if (std::system(cmd.c_str()) != 0)
    throw Error(fmt::format("cannot unpack Liberty file {} into {}", source.string(), dir.string()));
  fs::rename(tmp, target);
  return target;
}

}  // namespace

CellLibrary unpack_library(const CellLibrary& library, const fs::path& work_dir) {
  CellLibrary out = library;
  out.comb_lib = unpacked(library.comb_lib, work_dir / "liberty");
  out.seq_lib = unpacked(library.seq_lib, work_dir / "liberty");
  return out;
}

}  // namespace vapr::synth
