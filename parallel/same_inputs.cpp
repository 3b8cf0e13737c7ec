// The ranks' check that they agree on their inputs (same_inputs.h).
#include "vapr/parallel/same_inputs.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "vapr/core/error.h"
#include "vapr/core/provenance.h"

namespace vapr::parallel {

std::string executable_hash() { return content_hash("/proc/self/exe"); }

std::string folder_hash(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw ConfigError(fmt::format("{}: not a folder", dir.string()));
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::string all;
  for (const auto& f : files) all += std::filesystem::relative(f, dir).string() + "=" + content_hash(f) + ";";
  return fmt::format("fnv1a64:{:016x}", fnv1a64(all));
}

void require_same_inputs(Communicator& comm, const std::function<Inputs()>& inputs) {
  if (!comm.distributed()) {
    inputs();  // the same errors as a distributed run, from the one process
    return;
  }
  nlohmann::json mine;
  try {
    mine["inputs"] = nlohmann::json::array();
    for (const auto& [name, value] : inputs()) mine["inputs"].push_back({name, value});
  } catch (const std::exception& e) {
    mine = {{"error", e.what()}};
  }
  const std::vector<std::string> all = comm.all_gather(mine.dump());
  std::vector<nlohmann::json> ranks;
  for (const std::string& s : all) ranks.push_back(nlohmann::json::parse(s));
  for (size_t r = 0; r < ranks.size(); ++r)
    if (ranks[r].contains("error"))
      throw ConfigError(fmt::format("rank {} of {} could not read its inputs: {}", r, ranks.size(),
                                    ranks[r].at("error").get<std::string>()));
  // Each entry of rank 0 against every other rank: the first rank that differs, per entry.
  auto value_of = [](const nlohmann::json& rank, const std::string& name) -> std::string {
    for (const auto& entry : rank.at("inputs"))
      if (entry.at(0) == name) return entry.at(1).get<std::string>();
    return "(none)";
  };
  std::vector<std::string> names;
  for (const auto& rank : ranks)
    for (const auto& entry : rank.at("inputs"))
      if (std::find(names.begin(), names.end(), entry.at(0).get<std::string>()) == names.end())
        names.push_back(entry.at(0).get<std::string>());
  std::vector<std::string> differences;
  for (const std::string& name : names) {
    const std::string reference = value_of(ranks[0], name);
    for (size_t r = 1; r < ranks.size(); ++r) {
      const std::string other = value_of(ranks[r], name);
      if (other != reference) {
        differences.push_back(fmt::format("{} (rank 0: {}; rank {}: {})", name, reference, r, other));
        break;
      }
    }
  }
  if (!differences.empty())
    throw ConfigError(
        fmt::format("the {} ranks disagree on their inputs: {} differ{}; every rank needs the same "
                    "vapr binary, command line and data files",
                    ranks.size(), fmt::join(differences, ", "), differences.size() == 1 ? "s" : ""));
}

}  // namespace vapr::parallel
