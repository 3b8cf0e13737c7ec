// Provenance of stored figures: which machine, which revision, when, by which command.
// Every report vapr writes carries these, so a number never loses its context.
#pragma once

#include <string>

namespace vapr {

/// "model name" of the first CPU in /proc/cpuinfo, with the number of online cores.
std::string cpu_description();
/// `git rev-parse --short HEAD` of the working directory (with "-dirty" when modified), or
/// "unknown" outside a git checkout.
std::string git_revision();
/// Current UTC time, ISO 8601.
std::string utc_timestamp();

}  // namespace vapr
