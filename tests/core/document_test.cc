// The one reader of JSON and YAML documents (core/document.h): truncation, duplicate keys,
// numbers past a double, folders and missing files are errors naming the file.
#include "vapr/core/document.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/config_error.h"
#include "vapr/core/error.h"

namespace vapr {
namespace {

using test::config_error_of;

TEST(Document, JsonErrorsNameTheSourceAndPlace) {
  EXPECT_EQ(parse_json(R"({"a": [1, 2], "b": {"c": 3}})", "t.json")["b"]["c"], 3);
  EXPECT_NE(config_error_of([] { parse_json(R"({"a": [1, 2)", "t.json"); }).find("t.json: malformed JSON at byte"),
            std::string::npos);
  EXPECT_EQ(config_error_of([] { parse_json(R"({"a": 1, "b": {"c": 1, "c": 2}})", "t.json"); }),
            "t.json: key 'c' appears twice in one object");
  // The same key in two different objects is fine.
  EXPECT_EQ(parse_json(R"({"x": {"k": 1}, "y": {"k": 2}})", "t.json")["y"]["k"], 2);
  EXPECT_NE(config_error_of([] { parse_json(R"({"a": 1e99999})", "t.json"); }).find("t.json: malformed JSON"),
            std::string::npos);
}

TEST(Document, YamlDuplicatesAreRejectedAtEveryDepth) {
  EXPECT_EQ(parse_yaml("a: 1\nb:\n  c: 2\n", "t.yaml")["b"]["c"].as<int>(), 2);
  EXPECT_EQ(config_error_of([] { parse_yaml("a: 1\na: 2\n", "t.yaml"); }),
            "t.yaml: line 2: key 'a' appears twice in one mapping");
  EXPECT_EQ(config_error_of([] { parse_yaml("t:\n  - {x: 1, x: 2}\n", "t.yaml"); }),
            "t.yaml: line 2: key 'x' appears twice in one mapping");
  EXPECT_NE(config_error_of([] { parse_yaml("a: [1,\n", "t.yaml"); }).find("t.yaml: malformed YAML at line"),
            std::string::npos);
  // A complex key ("? -", a sequence as key): found by fuzz_device_profile, where reading it
  // as a string threw inside yaml-cpp.
  EXPECT_EQ(config_error_of([] { parse_yaml("?\n-\n#-", "t.yaml"); }),
            "t.yaml: line 2: a mapping key must be a plain string");
}

TEST(Document, FilesThatCannotBeReadAreNamed) {
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_EQ(config_error_of([&] { read_json_file(dir); }), dir.string() + ": is a folder, expected a file");
  EXPECT_EQ(config_error_of([&] { read_yaml_file(dir / "vapr_no_such_file.yaml"); }),
            (dir / "vapr_no_such_file.yaml").string() + ": cannot open");
}

// Compressed traces: a .gz file reads as its contents; a cut stream is an error, not a short text.
TEST(Document, GzipFilesAreReadWholeOrNotAtAll) {
  const auto path = std::filesystem::temp_directory_path() / "vapr_document_test.json.gz";
  const std::string text = R"({"values": [")" + std::string(200000, 'x') + "\"]}";
  gzFile out = gzopen(path.c_str(), "wb");
  ASSERT_NE(out, nullptr);
  ASSERT_EQ(gzwrite(out, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
  gzclose(out);
  EXPECT_EQ(read_text_file(path), text);
  EXPECT_EQ(read_json_file(path)["values"].size(), 1u);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  const std::string error = config_error_of([&] { read_text_file(path); });
  EXPECT_EQ(error.rfind(path.string() + ": gzip", 0), 0u) << error;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace vapr
