#include "vapr/core/json_fields.h"

#include <fmt/format.h>

#include <cmath>

#include "vapr/core/error.h"

namespace vapr {

void JsonFields::fail(const std::string& pointer, const std::string& what) const {
  throw ConfigError(fmt::format("{}: {}: {}", file_, pointer.empty() ? "/" : pointer, what));
}

const nlohmann::json& JsonFields::member(const nlohmann::json& j, const std::string& pointer,
                                         const std::string& key) const {
  if (!j.is_object()) fail(pointer, "expected an object");
  const auto it = j.find(key);
  if (it == j.end()) fail(pointer + "/" + key, "missing");
  return *it;
}

std::string JsonFields::string(const nlohmann::json& j, const std::string& pointer, const std::string& key) const {
  const nlohmann::json& v = member(j, pointer, key);
  if (!v.is_string()) fail(pointer + "/" + key, "expected a string");
  return v.get<std::string>();
}

uint64_t JsonFields::count(const nlohmann::json& j, const std::string& pointer, const std::string& key,
                           uint64_t min) const {
  const nlohmann::json& v = member(j, pointer, key);
  if (!v.is_number_unsigned())
    fail(pointer + "/" + key, fmt::format("expected a non-negative integer, found {}", v.dump()));
  const uint64_t x = v.get<uint64_t>();
  if (x < min) fail(pointer + "/" + key, fmt::format("{} is less than {}", x, min));
  return x;
}

double JsonFields::number(const nlohmann::json& j, const std::string& pointer, const std::string& key,
                          double min) const {
  const nlohmann::json& v = member(j, pointer, key);
  if (!v.is_number()) fail(pointer + "/" + key, fmt::format("expected a number, found {}", v.dump()));
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < min)
    fail(pointer + "/" + key, fmt::format("{} is not a finite number >= {}", v.dump(), min));
  return x;
}

}  // namespace vapr
