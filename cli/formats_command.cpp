// `vapr formats`: the presets and the search catalog with their derived properties.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/format_name.h"

namespace vapr::cli {
namespace {

struct Properties {
  float max_finite, min_normal, min_subnormal;
};

Properties properties_of(const core::FpFormat& f) {
  return {core::decode(f.max_finite_magnitude(), f), core::decode(1u << f.man_bits, f),
          f.man_bits > 0 ? core::decode(1u, f) : core::decode(1u << f.man_bits, f)};
}

nlohmann::ordered_json to_json(std::string_view group, std::string_view name, const core::FpFormat& f) {
  const Properties p = properties_of(f);
  nlohmann::ordered_json j;
  j["group"] = group;
  j["name"] = name;
  j["canonical"] = core::format_name(f);
  j["width"] = f.width();
  j["exp_bits"] = f.exp_bits;
  j["man_bits"] = f.man_bits;
  j["bias"] = f.bias();
  j["max_finite"] = p.max_finite;
  j["min_normal"] = p.min_normal;
  j["min_subnormal"] = p.min_subnormal;
  j["specials"] = core::to_string(f.specials);
  j["overflow"] = core::to_string(f.overflow);
  j["rounding"] = core::to_string(f.rounding);
  j["subnormals"] = core::to_string(f.subnormals);
  j["values_per_word"] = f.values_per_word();
  return j;
}

void print_table(std::string_view title, const auto& entries) {
  fmt::print("{}\n", title);
  fmt::print("  {:<7} {:>5} {:>2} {:>2} {:>4} {:>13} {:>13} {:>13} {:<8} {:<10} {:>8}\n", "name", "width", "E", "M",
             "bias", "max finite", "min normal", "min subnorm", "specials", "overflow", "per word");
  for (const core::NamedFormat& n : entries) {
    const Properties p = properties_of(n.format);
    fmt::print("  {:<7} {:>5} {:>2} {:>2} {:>4} {:>13.6g} {:>13.6g} {:>13.6g} {:<8} {:<10} {:>8}\n", n.name,
               n.format.width(), n.format.exp_bits, n.format.man_bits, n.format.bias(), p.max_finite, p.min_normal,
               p.min_subnormal, core::to_string(n.format.specials), core::to_string(n.format.overflow),
               n.format.values_per_word());
  }
}

}  // namespace

void add_formats_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("formats", "List the preset formats and the 21-format search catalog");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Print one JSON array instead of tables");
  cmd->callback([json] {
    if (*json) {
      nlohmann::ordered_json all = nlohmann::ordered_json::array();
      for (const auto& n : core::kPresets) all.push_back(to_json("preset", n.name, n.format));
      for (const auto& n : core::kCatalog) all.push_back(to_json("catalog", n.name, n.format));
      fmt::print("{}\n", all.dump(2));
      return;
    }
    print_table("Presets (round to nearest-even, subnormals kept):", core::kPresets);
    fmt::print("\n");
    print_table("Search catalog (nearest-even, subnormals kept, saturating):", core::kCatalog);
    fmt::print("\nNames: {}\n", core::format_grammar_help());
  });
}
VAPR_REGISTER_COMMAND(10, add_formats_command);

}  // namespace vapr::cli
