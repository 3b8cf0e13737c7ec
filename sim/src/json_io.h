// JSON forms of the simulator's configurations and results: how a child process hands its
// results back, and the body of the vapr.converter-timing/1 records (converter_timing.h).
#pragma once

#include <nlohmann/json.hpp>

#include "vapr/core/fp_format.h"
#include "vapr/sim/sim_config.h"

namespace vapr::sim {

nlohmann::json to_json(const SimConfig& config);
nlohmann::json to_json(const UnitTiming& unit);
nlohmann::json to_json(const PhaseResult& phase);
nlohmann::json to_json(const SimResult& result);
UnitTiming unit_from_json(const nlohmann::json& j);
SimResult result_from_json(const nlohmann::json& j, const SimConfig& config);

namespace detail {
/// Index of `format` in vapr_pkg::FORMATS (rtl/vapr_pkg.sv: the catalog in kCatalog order,
/// then kPresets, then e4m3fn:nosat and e5m2:nosat), matched on E, M, specials and overflow
/// (rounding and subnormal flush are per-operation inputs); throws vapr::ConfigError for a
/// format the RTL table lacks.
uint32_t rtl_format_index(const core::FpFormat& format);
/// kSm placement: the default thread instructions per converted value (see sim_config.cpp).
double default_sm_ops_per_value(const core::FpFormat& format);
}  // namespace detail

}  // namespace vapr::sim
