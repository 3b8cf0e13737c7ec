// Field access into a parsed JSON document (document.h) whose every error names the file and
// the JSON pointer of what is missing or wrong, "FILE: /records/3/unit/pack: missing", as a
// ConfigError. Shared by the schema readers whose checks are these (converter timing, synth's
// power figures); the trace reader has its own, stricter rules (core/src/trace.cpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace vapr {

class JsonFields {
 public:
  /// `file` is what the errors name.
  explicit JsonFields(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const;
  /// `j`[key]; `j` must be an object and hold the key.
  const nlohmann::json& member(const nlohmann::json& j, const std::string& pointer, const std::string& key) const;
  std::string string(const nlohmann::json& j, const std::string& pointer, const std::string& key) const;
  /// A non-negative integer (no fraction, no sign, within 64 bits) >= `min`.
  uint64_t count(const nlohmann::json& j, const std::string& pointer, const std::string& key, uint64_t min) const;
  /// A finite number >= `min`.
  double number(const nlohmann::json& j, const std::string& pointer, const std::string& key, double min) const;

 private:
  std::string file_;
};

}  // namespace vapr
