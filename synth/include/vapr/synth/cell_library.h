// Standard-cell libraries the synthesis flow maps to, and where their Liberty files live.
//
// ABC maps logic against one combinational library and dfflibmap maps flip-flops against a
// sequential one (the same file for OSU and Nangate; two files for ASAP7). Paths are settings,
// never copied into the repository: compressed files are unpacked into the work folder at
// run time because Yosys 0.23 cannot read .gz.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace vapr::synth {

struct CellLibrary {
  std::string name;                ///< short key: "osu018", "nangate45", "asap7"
  std::string description;         ///< what the report prints, with process node and corner
  std::filesystem::path comb_lib;  ///< Liberty file ABC maps logic to (.lib or .lib.gz)
  std::filesystem::path seq_lib;   ///< Liberty file dfflibmap maps flops to (.lib or .lib.gz)
  double node_nm = 0;              ///< drawn feature size, for labels only
  double time_unit_ps = 1;         ///< the Liberty time unit in ps (1 for ps, 1000 for ns)
  std::string driving_cell;        ///< cell that drives every input (ABC and STA)
  std::string driving_pin;         ///< its output pin, for OpenSTA
  double output_load = 0;          ///< load on every output, in the library's capacitance unit
  std::string load_unit;           ///< "fF" or "pF", for the report
};

/// Where the three libraries are found; defaults come from the build configuration.
struct LibrarySettings {
  std::filesystem::path osu018_lib;   ///< osu018_stdcells.lib (Debian qflow-tech-osu018)
  std::filesystem::path liberty_dir;  ///< folder with the ASAP7 and Nangate45 .lib.gz files
};

/// The defaults: the CMake cache variable VAPR_OSU018_LIB and data/liberty (vapr::data_dir()).
LibrarySettings default_library_settings();

/// Every library whose files exist under `settings`, OSU first.
std::vector<CellLibrary> available_libraries(const LibrarySettings& settings);

/// The library called `name`; throws vapr::ConfigError naming the missing file or the known
/// names.
CellLibrary find_library(const LibrarySettings& settings, const std::string& name);

/// Returns a copy whose Liberty paths are plain files: .gz inputs are unpacked once into
/// `work_dir`/liberty/ (atomically, re-unpacked when the source is newer). Throws vapr::Error.
CellLibrary unpack_library(const CellLibrary& library, const std::filesystem::path& work_dir);

}  // namespace vapr::synth
