// One SystemC simulation per child process (model_run.cpp says why): the child runs `body` and
// hands its JSON back; an exception there becomes vapr::Error here. SystemC-free header.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>

namespace vapr::sim::detail {

nlohmann::json run_isolated(const std::function<nlohmann::json()>& body);

}  // namespace vapr::sim::detail
