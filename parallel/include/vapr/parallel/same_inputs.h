// Before ranks share out work, they check that they would compute the same thing: the same
// binary, the same command and settings, the same dataset and robot files. A host with another
// build or a stale copy of the data would otherwise fold silently different results into one
// report or state file.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "vapr/parallel/communicator.h"

namespace vapr::parallel {

/// What a rank's results depend on, by name ("binary", "dataset", ...), each value a hash or
/// a short text; compared entry by entry.
using Inputs = std::vector<std::pair<std::string, std::string>>;

/// Collective. Every rank calls `inputs` (an exception in it becomes that rank's error) and
/// compares the results: when a rank failed, or any entry differs between ranks, every rank
/// throws the same ConfigError, naming the failing rank or each entry that differs with the
/// ranks and values on either side. One process: only calls `inputs` (its errors propagate).
void require_same_inputs(Communicator& comm, const std::function<Inputs()>& inputs);

/// "fnv1a64:<hex>" of the running executable's bytes (/proc/self/exe): the binary's version,
/// whatever folder or host it runs from.
std::string executable_hash();
/// "fnv1a64:<hex>" over the names and content hashes of the regular files under `dir`
/// (recursively, sorted by path); throws ConfigError when `dir` is not a folder.
std::string folder_hash(const std::filesystem::path& dir);

}  // namespace vapr::parallel
