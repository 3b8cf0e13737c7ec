// Converter timing tables: per converter configuration, what the SystemC model measured
// (latency, sustained throughput, stall cycles, bytes moved versus FP32), written as JSON of
// schema vapr.converter-timing/1 for gpu_model/. sim/README.md documents the schema.
#pragma once

#include <string>
#include <vector>

#include "vapr/sim/sim_config.h"

namespace vapr::sim {

inline constexpr const char* kConverterTimingSchema = "vapr.converter-timing/1";

/// What to sweep: every combination of the lists, on one device and stream.
struct TimingSweep {
  std::string device = "h100_sxm5_80gb";
  std::vector<std::string> formats;
  std::vector<int> lanes_per_cycle = {32};
  std::vector<int> pipe_regs = {1};
  std::vector<int> units_per_sm = {1};
  StreamConfig stream;  ///< direction is ignored: load and store both run
  bool measured_bandwidth = false;
};

/// One converter configuration's measurements.
struct TimingRecord {
  ConverterConfig converter;
  UnitTiming pack, unpack;        ///< the unit on its own
  SimResult lsu_load, lsu_store;  ///< the proposed placement in the memory path
  SimResult sm_load, sm_store;    ///< the same format converted by SM instructions
};

struct TimingTable {
  TimingSweep sweep;
  PathParams path;
  SimResult fp32_load, fp32_store;  ///< baseline: FP32 stored as is
  std::vector<TimingRecord> records;
};

/// Runs the sweep (each run in its own process); `progress` is called after each record.
TimingTable run_timing_sweep(const TimingSweep& sweep, void (*progress)(const TimingRecord&, void*) = nullptr,
                             void* user = nullptr);

/// The table as vapr.converter-timing/1 JSON (with machine, revision and command).
std::string timing_json(const TimingTable& table, const std::string& command);

/// The table as Markdown, one row per record.
std::string timing_markdown(const TimingTable& table, const std::string& command);

}  // namespace vapr::sim
