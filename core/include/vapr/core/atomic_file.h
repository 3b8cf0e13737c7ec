// Atomic output files: write to a temporary beside the target, then rename over it, so that
// a failed or interrupted run never leaves a half-written result or loses an earlier one.
#pragma once

#include <filesystem>
#include <string_view>

namespace vapr {

/// Writes `content` to `path` atomically (creating parent folders); throws vapr::Error.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace vapr
