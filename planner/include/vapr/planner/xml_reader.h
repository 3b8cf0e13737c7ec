// A small XML reader, enough for URDF: elements, attributes, comments, the XML declaration,
// DOCTYPE and text (ignored). No XML library is available on every machine vapr builds on,
// and URDF needs nothing more. Errors are vapr::ConfigError naming the source and line.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vapr::planner {

struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::vector<XmlElement> children;
  int line = 0;

  /// The attribute, or nullptr.
  const std::string* attribute(std::string_view key) const;
  /// The first child element of that name, or nullptr.
  const XmlElement* child(std::string_view child_name) const;
};

/// Parses one document; `source` names it in messages. Returns the root element.
XmlElement parse_xml(std::string_view text, std::string_view source);

}  // namespace vapr::planner
