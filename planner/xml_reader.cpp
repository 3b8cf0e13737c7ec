// The small XML reader of xml_reader.h: a recursive-descent parser over the text.
#include "vapr/planner/xml_reader.h"

#include <fmt/format.h>

#include "vapr/core/error.h"

namespace vapr::planner {

const std::string* XmlElement::attribute(std::string_view key) const {
  const auto it = attributes.find(std::string(key));
  return it == attributes.end() ? nullptr : &it->second;
}

const XmlElement* XmlElement::child(std::string_view child_name) const {
  for (const XmlElement& c : children)
    if (c.name == child_name) return &c;
  return nullptr;
}

namespace {

class Parser {
 public:
  Parser(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  XmlElement document() {
    skip_misc();
    if (at_end()) fail("no root element");
    XmlElement root = element();
    skip_misc();
    if (!at_end()) fail("text after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(std::string_view what) const {
    throw ConfigError(fmt::format("{}:{}: malformed XML: {}", source_, line_, what));
  }
  bool at_end() const { return pos_ >= text_.size(); }
  bool starts(std::string_view s) const { return text_.substr(pos_, s.size()) == s; }
  void advance(size_t n) {
    for (size_t i = 0; i < n && pos_ < text_.size(); ++i)
      if (text_[pos_++] == '\n') ++line_;
  }
  void skip_space() {
    while (!at_end() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r' || text_[pos_] == '\n'))
      advance(1);
  }
  void skip_until(std::string_view end, std::string_view what) {
    const size_t at = text_.find(end, pos_);
    if (at == std::string_view::npos) fail(fmt::format("unterminated {}", what));
    advance(at + end.size() - pos_);
  }
  // Comments, processing instructions, DOCTYPE and text between elements.
  void skip_misc() {
    for (;;) {
      skip_space();
      if (starts("<!--"))
        skip_until("-->", "comment");
      else if (starts("<?"))
        skip_until("?>", "processing instruction");
      else if (starts("<!"))
        skip_until(">", "declaration");
      else
        return;
    }
  }
  static bool name_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == ':' ||
           c == '-' || c == '.';
  }
  std::string name() {
    const size_t begin = pos_;
    while (!at_end() && name_char(text_[pos_])) advance(1);
    if (pos_ == begin) fail("expected a name");
    return std::string(text_.substr(begin, pos_ - begin));
  }
  std::string unescape(std::string_view raw) const {
    std::string out;
    for (size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '&') {
        out += raw[i];
        continue;
      }
      const size_t semi = raw.find(';', i);
      if (semi == std::string_view::npos) fail("unterminated entity");
      const std::string_view ent = raw.substr(i + 1, semi - i - 1);
      if (ent == "amp")
        out += '&';
      else if (ent == "lt")
        out += '<';
      else if (ent == "gt")
        out += '>';
      else if (ent == "quot")
        out += '"';
      else if (ent == "apos")
        out += '\'';
      else
        fail(fmt::format("unknown entity &{};", ent));
      i = semi;
    }
    return out;
  }
  XmlElement element() {
    if (!starts("<")) fail("expected '<'");
    XmlElement e;
    e.line = line_;
    advance(1);
    e.name = name();
    for (;;) {
      skip_space();
      if (at_end()) fail(fmt::format("unterminated tag <{}>", e.name));
      if (starts("/>")) {
        advance(2);
        return e;
      }
      if (starts(">")) {
        advance(1);
        break;
      }
      const std::string key = name();
      skip_space();
      if (!starts("=")) fail(fmt::format("attribute {} of <{}> has no value", key, e.name));
      advance(1);
      skip_space();
      if (at_end() || (text_[pos_] != '"' && text_[pos_] != '\'')) fail(fmt::format("attribute {} is not quoted", key));
      const char quote = text_[pos_];
      advance(1);
      const size_t end = text_.find(quote, pos_);
      if (end == std::string_view::npos) fail(fmt::format("unterminated value of attribute {}", key));
      const std::string value = unescape(text_.substr(pos_, end - pos_));
      advance(end + 1 - pos_);
      if (!e.attributes.emplace(key, value).second) fail(fmt::format("attribute {} repeated in <{}>", key, e.name));
    }
    for (;;) {  // content
      const size_t lt = text_.find('<', pos_);
      if (lt == std::string_view::npos) fail(fmt::format("element <{}> (line {}) is not closed", e.name, e.line));
      advance(lt - pos_);
      if (starts("<!--"))
        skip_until("-->", "comment");
      else if (starts("<![CDATA["))
        skip_until("]]>", "CDATA section");
      else if (starts("<?"))
        skip_until("?>", "processing instruction");
      else if (starts("</")) {
        advance(2);
        const std::string closing = name();
        if (closing != e.name) fail(fmt::format("</{}> closes <{}> opened on line {}", closing, e.name, e.line));
        skip_space();
        if (!starts(">")) fail("expected '>'");
        advance(1);
        return e;
      } else {
        e.children.push_back(element());
      }
    }
  }

  std::string_view text_;
  std::string_view source_;
  size_t pos_ = 0;
  int line_ = 1;
};

}  // namespace

XmlElement parse_xml(std::string_view text, std::string_view source) { return Parser(text, source).document(); }

}  // namespace vapr::planner
