// JSON and YAML documents with the checks every reader needs; see document.h.
#include "vapr/core/document.h"

#include <fmt/format.h>

#include <zlib.h>

#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "vapr/core/error.h"

namespace vapr {
namespace {

// Rejects a YAML mapping that holds one key twice (yaml-cpp keeps both and finds the first),
// or a key that is not a plain string (YAML's "? [a, b]" complex keys: no vapr schema has them,
// and reading one as a string throws inside yaml-cpp; found by fuzz_device_profile).
void check_unique_yaml_keys(const YAML::Node& node, std::string_view source) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& item : node) {
      if (!item.first.IsScalar())
        throw ConfigError(
            fmt::format("{}: line {}: a mapping key must be a plain string", source, item.first.Mark().line + 1));
      const std::string key = item.first.Scalar();
      if (!seen.insert(key).second)
        throw ConfigError(
            fmt::format("{}: line {}: key '{}' appears twice in one mapping", source, item.first.Mark().line + 1, key));
      check_unique_yaml_keys(item.second, source);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) check_unique_yaml_keys(item, source);
  }
}

// A .gz file through zlib: large measured traces are committed compressed. A truncated or
// corrupt stream is an error, never a short document.
std::string read_gzip_file(const std::filesystem::path& path) {
  gzFile in = gzopen(path.c_str(), "rb");
  if (in == nullptr) throw ConfigError(fmt::format("{}: cannot open", path.string()));
  std::string text;
  char buffer[1 << 16];
  int n = 0;
  while ((n = gzread(in, buffer, sizeof buffer)) > 0) text.append(buffer, static_cast<size_t>(n));
  int code = Z_OK;
  const std::string why = gzerror(in, &code);  // Z_BUF_ERROR: the stream ends before its trailer
  gzclose(in);
  if (n < 0 || code != Z_OK)
    throw ConfigError(fmt::format("{}: gzip read failed ({}): corrupt or truncated file", path.string(), why));
  return text;
}

}  // namespace

std::string read_text_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError(fmt::format("{}: is a folder, expected a file", path.string()));
  if (path.extension() == ".gz") return read_gzip_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(fmt::format("{}: read failed", path.string()));
  return text.str();
}

nlohmann::json parse_json(std::string_view text, std::string_view source) {
  // One set of keys per open object; the parser callback sees every key as it is read.
  std::vector<std::set<std::string>> open_objects;
  std::string duplicate;
  const nlohmann::json::parser_callback_t track_keys = [&](int, nlohmann::json::parse_event_t event,
                                                           nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) open_objects.emplace_back();
    if (event == Event::object_end && !open_objects.empty()) open_objects.pop_back();
    if (event == Event::key && !open_objects.empty() && duplicate.empty() &&
        !open_objects.back().insert(parsed.get<std::string>()).second)
      duplicate = parsed.get<std::string>();
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end(), track_keys);
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(fmt::format("{}: malformed JSON at byte {}: {}", source, e.byte, e.what()));
  } catch (const nlohmann::json::exception& e) {  // out_of_range: a number past a double's range
    throw ConfigError(fmt::format("{}: malformed JSON: {}", source, e.what()));
  }
  if (!duplicate.empty()) throw ConfigError(fmt::format("{}: key '{}' appears twice in one object", source, duplicate));
  return j;
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  return parse_json(read_text_file(path), path.string());
}

YAML::Node parse_yaml(std::string_view text, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw ConfigError(
        fmt::format("{}: malformed YAML at line {}, column {}: {}", source, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  check_unique_yaml_keys(root, source);
  return root;
}

YAML::Node read_yaml_file(const std::filesystem::path& path) { return parse_yaml(read_text_file(path), path.string()); }

}  // namespace vapr
