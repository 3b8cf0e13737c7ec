// The one reader of JSON and YAML documents: every file vapr reads (traces, precision
// configurations, device profiles, converter timing, search and rtl-verify state, replay
// manifests, problem sets) goes through it, so the failures a careless or hostile file can cause
// are handled once. Each error is a ConfigError naming the file and, where the parser knows it,
// the line or byte offset:
//   - a missing or unreadable file, a folder where a file is expected;
//   - a syntax error or a truncated file;
//   - a key given twice in one object or mapping (nlohmann and yaml-cpp would silently keep
//     one of them: the last in JSON, the first in YAML);
//   - a number past the range of a double (1e99999).
// Field checks (types, ranges) belong to the schema readers that use these documents; numbers
// there go through vapr/core/number.h.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace vapr {

/// The bytes of a regular file, decompressed when its name ends in ".gz"; throws
/// ConfigError("<path>: ...") when it cannot be read or its gzip stream is corrupt or truncated.
std::string read_text_file(const std::filesystem::path& path);

/// Parses JSON text; `source` names it in errors (a file name, "--flag", ...).
nlohmann::json parse_json(std::string_view text, std::string_view source);
/// read_text_file + parse_json.
nlohmann::json read_json_file(const std::filesystem::path& path);

/// Parses YAML text (duplicate keys rejected at every depth).
YAML::Node parse_yaml(std::string_view text, std::string_view source);
/// read_text_file + parse_yaml.
YAML::Node read_yaml_file(const std::filesystem::path& path);

}  // namespace vapr
