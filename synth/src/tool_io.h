// The flow's file and tool helpers, shared by flow.cpp and power.cpp (internal to synth/).
#pragma once

#include <filesystem>
#include <map>
#include <string>

namespace vapr::synth::detail {

/// A file's bytes; throws vapr::Error naming it.
std::string read_text(const std::filesystem::path& path);
/// Hash of a file's contents (memoised by path, size and time).
std::string content_hash(const std::filesystem::path& path);
/// A script template with its {{KEY}} fields filled; throws vapr::Error on a field left over.
std::string fill(std::string text, const std::map<std::string, std::string>& fields,
                 const std::filesystem::path& source);
/// First line a shell command prints (memoised).
std::string first_line_of(const std::string& command);
/// A path single-quoted for the shell.
std::string quote(const std::filesystem::path& p);
/// A number as the scripts take it (6 significant digits).
std::string num(double v);
/// The text between "VAPR_SECTION name" and the next section marker ("" when absent).
std::string section(const std::string& log, const std::string& name);
/// Writes `name`.gp into `dir` and runs `gnuplot` on it there (the script names its output);
/// false when gnuplot failed, its log left as `name`.gnuplot.log.
bool run_gnuplot(const std::filesystem::path& dir, const std::string& gnuplot, const std::string& name,
                 const std::string& script);

}  // namespace vapr::synth::detail
