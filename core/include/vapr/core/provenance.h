// Provenance of stored figures: which machine, which revision, when, by which command.
// Every report vapr writes carries these, so a number never loses its context.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace vapr {

/// "model name" of the first CPU in /proc/cpuinfo, with the number of online cores.
std::string cpu_description();
/// `git rev-parse --short HEAD` of the working directory (with "-dirty" when modified), or
/// "unknown" outside a git checkout.
std::string git_revision();
/// Current UTC time, ISO 8601.
std::string utc_timestamp();
/// `path` relative to `base` when it lies inside it (reports name repository files the same way
/// on every machine), else `path` unchanged. An empty base leaves every path as it is.
std::string path_for_report(const std::filesystem::path& path, const std::filesystem::path& base);
/// 64-bit FNV-1a of `data`: the hash of synth's result cache and of content_hash.
uint64_t fnv1a64(std::string_view data, uint64_t seed = 0xcbf29ce484222325ull);
/// "fnv1a64:<16 hex digits>" of a file's bytes: what a state file is keyed by, so that another
/// file with the same name (or the same file edited) never resumes from stale results.
/// Throws vapr::ConfigError (document.h's read_text_file) when the file cannot be read.
std::string content_hash(const std::filesystem::path& path);

}  // namespace vapr
