// Reading and writing precision configurations; see precision_config.h for the schema.
#include "vapr/core/precision_config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"

namespace vapr::core {
namespace {

int tensor_index(std::string_view name) {
  const auto it = std::find(kTensorNames.begin(), kTensorNames.end(), name);
  return it == kTensorNames.end() ? -1 : static_cast<int>(it - kTensorNames.begin());
}

std::string tensor_list() {
  std::string out;
  for (std::string_view n : kTensorNames) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// The syntax-independent part: `where` names the location of each key for messages.
class ConfigBuilder {
 public:
  explicit ConfigBuilder(std::string_view source) : source_(source) {}

  void set_schema(const std::string& value, const std::string& where) {
    if (value != kPrecisionSchema)
      fail(where, fmt::format("schema '{}' is not supported (expected '{}')", value, kPrecisionSchema));
    has_schema_ = true;
  }
  void set_name(const std::string& value) { config_.name = value; }
  void set_tensor(const std::string& tensor, const std::string& format, const std::string& where) {
    const int index = tensor_index(tensor);
    if (index < 0) fail(where, fmt::format("unknown tensor '{}' (expected one of: {})", tensor, tensor_list()));
    try {
      if (is_block_format_name(format)) {
        config_.blocks[index] = parse_block_format(format);
        config_.formats[index] = config_.blocks[index]->element;
      } else {
        config_.blocks[index].reset();
        config_.formats[index] = parse_format(format);
      }
    } catch (const ConfigError& e) {
      fail(where, fmt::format("tensor '{}': {}", tensor, e.what()));
    }
  }
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw ConfigError(fmt::format("{}: {}: {}", source_, where, what));
  }
  PrecisionConfig finish(bool has_tensors) {
    if (!has_schema_) fail("top level", fmt::format("missing key 'schema' (expected '{}')", kPrecisionSchema));
    if (!has_tensors) fail("top level", "missing key 'tensors'");
    return config_;
  }

 private:
  std::string source_;
  PrecisionConfig config_{"unnamed"};
  bool has_schema_ = false;
};

std::string yaml_where(const YAML::Node& node, std::string_view key) {
  return fmt::format("line {}, key '{}'", node.Mark().line + 1, key);
}

std::string yaml_scalar(const YAML::Node& node, std::string_view key, ConfigBuilder& builder) {
  if (!node.IsScalar()) builder.fail(yaml_where(node, key), "expected a string");
  return node.Scalar();
}

PrecisionConfig parse_yaml(std::string_view text, std::string_view source) {
  ConfigBuilder builder(source);
  const YAML::Node root = vapr::parse_yaml(text, source);
  if (!root.IsMap()) builder.fail("top level", "expected a mapping with keys schema, name, tensors");
  bool has_tensors = false;
  for (const auto& item : root) {
    const std::string key = item.first.IsScalar() ? item.first.Scalar() : "?";
    const YAML::Node& value = item.second;
    if (key == "schema") {
      builder.set_schema(yaml_scalar(value, key, builder), yaml_where(item.first, key));
    } else if (key == "name") {
      builder.set_name(yaml_scalar(value, key, builder));
    } else if (key == "tensors") {
      if (!value.IsMap()) builder.fail(yaml_where(item.first, key), "expected a mapping tensor: format");
      for (const auto& tensor : value) {
        const std::string tname = tensor.first.IsScalar() ? tensor.first.Scalar() : "?";
        builder.set_tensor(tname, yaml_scalar(tensor.second, tname, builder),
                           yaml_where(tensor.first, "tensors." + tname));
      }
      has_tensors = true;
    } else {
      builder.fail(yaml_where(item.first, key), fmt::format("unknown key '{}' (expected schema, name, tensors)", key));
    }
  }
  return builder.finish(has_tensors);
}

PrecisionConfig parse_json(std::string_view text, std::string_view source) {
  ConfigBuilder builder(source);
  const nlohmann::json root = vapr::parse_json(text, source);
  if (!root.is_object()) builder.fail("top level", "expected an object with keys schema, name, tensors");
  auto string_of = [&](const nlohmann::json& value, const std::string& key) {
    if (!value.is_string()) builder.fail(fmt::format("key '{}'", key), "expected a string");
    return value.get<std::string>();
  };
  bool has_tensors = false;
  for (const auto& [key, value] : root.items()) {
    if (key == "schema") {
      builder.set_schema(string_of(value, key), "key 'schema'");
    } else if (key == "name") {
      builder.set_name(string_of(value, key));
    } else if (key == "tensors") {
      if (!value.is_object()) builder.fail("key 'tensors'", "expected an object tensor: format");
      for (const auto& [tname, format] : value.items()) {
        const std::string path = "tensors." + tname;
        builder.set_tensor(tname, string_of(format, path), fmt::format("key '{}'", path));
      }
      has_tensors = true;
    } else {
      builder.fail(fmt::format("key '{}'", key), "unknown key (expected schema, name, tensors)");
    }
  }
  return builder.finish(has_tensors);
}

}  // namespace

PrecisionConfig parse_precision_config(std::string_view text, ConfigSyntax syntax, std::string_view source) {
  return syntax == ConfigSyntax::kJson ? parse_json(text, source) : parse_yaml(text, source);
}

PrecisionConfig load_precision_config(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  ConfigSyntax syntax;
  if (ext == ".json")
    syntax = ConfigSyntax::kJson;
  else if (ext == ".yaml" || ext == ".yml")
    syntax = ConfigSyntax::kYaml;
  else
    throw ConfigError(fmt::format("{}: unknown extension '{}' (expected .yaml, .yml or .json)", path.string(), ext));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open file", path.string()));
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_precision_config(buffer.str(), syntax, path.string());
}

std::string precision_config_to_json(const PrecisionConfig& config) {
  nlohmann::ordered_json out;
  out["schema"] = kPrecisionSchema;
  out["name"] = config.name;
  for (size_t i = 0; i < kTensorCount; ++i)
    out["tensors"][std::string(kTensorNames[i])] = config.format_name_of(static_cast<Tensor>(i));
  return out.dump(2) + "\n";
}

size_t PrecisionConfig::storage_bytes(Tensor t, size_t count) const {
  if (const auto& b = block(t)) return b->packed_bytes(count);
  return packed_bytes(count, format(t));
}

double PrecisionConfig::bits_per_value(Tensor t) const {
  if (const auto& b = block(t)) return b->bits_per_value();
  return 32.0 / format(t).values_per_word();  // floor(32 / width) codes a word (pack.h)
}

std::string PrecisionConfig::format_name_of(Tensor t) const {
  if (const auto& b = block(t)) return block_format_name(*b);
  return format_name(format(t));
}

}  // namespace vapr::core
