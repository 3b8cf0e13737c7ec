// `vapr trace`: validate, summarise, fold and export kernel traces (schema vapr.trace/1).
#include <fmt/format.h>

#include <map>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/trace.h"

namespace vapr::cli {
namespace {

void print_summary(const std::string& path, const core::Trace& trace) {
  struct Row {
    uint64_t calls = 0;
    double time_us = 0;
    uint64_t tensor_bytes = 0;
    double pairs = 0, pair_calls = 0;  // L-BFGS pairs held, where the records carry them
  };
  std::map<std::pair<int, std::string>, Row> rows;
  uint64_t calls = 0;
  double total_us = 0;
  for (const core::KernelInvocation& k : trace.invocations) {
    Row& row = rows[{static_cast<int>(k.phase), k.kernel}];
    const double n = static_cast<double>(k.count());
    row.calls += k.count();
    row.time_us += k.time_us * n;
    row.tensor_bytes += k.tensor_bytes() * k.count();
    if (k.lbfgs_pairs) {
      row.pairs += *k.lbfgs_pairs * n;
      row.pair_calls += n;
    }
    calls += k.count();
    total_us += k.time_us * n;
  }
  fmt::print("{}: {} records, {} invocations, {:.1f} us in kernels (gpu: {}, storage: {})\n", path,
             trace.invocations.size(), calls, total_us, trace.source_field("gpu"), trace.source_field("storage"));
  fmt::print("  {:<9} {:<24} {:>9} {:>12} {:>7} {:>14}\n", "phase", "kernel", "calls", "time us", "share", "tensor MB");
  for (const auto& [key, row] : rows)
    fmt::print(
        "  {:<9} {:<24} {:>9} {:>12.1f} {:>6.1f}% {:>14.3f}{}\n", core::kPhaseNames[key.first], key.second, row.calls,
        row.time_us, total_us > 0 ? 100.0 * row.time_us / total_us : 0.0, static_cast<double>(row.tensor_bytes) / 1e6,
        row.pair_calls > 0 ? fmt::format("  (L-BFGS pairs held per seed: {:.2f})", row.pairs / row.pair_calls) : "");
}

}  // namespace

void add_trace_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("trace", "Validate, summarise, fold, compare and export kernel traces (vapr.trace/1)");
  cmd->require_subcommand(1);

  auto files = std::make_shared<std::vector<std::string>>();
  auto* validate =
      cmd->add_subcommand("validate", "Check trace files against the schema; exit non-zero on the first bad one");
  validate->add_option("files", *files, "Trace files")->required()->check(CLI::ExistingFile);
  validate->callback([files] {
    for (const std::string& f : *files) {
      const core::Trace t = core::read_trace(f);
      fmt::print("{}: ok, {} records\n", f, t.invocations.size());
    }
  });

  auto summary_file = std::make_shared<std::string>();
  auto* summary = cmd->add_subcommand("summary", "Time and tensor bytes per phase and kernel");
  summary->add_option("file", *summary_file, "Trace file")->required()->check(CLI::ExistingFile);
  summary->callback([summary_file] { print_summary(*summary_file, core::read_trace(*summary_file)); });

  struct InOut {
    std::string in, out;
  };
  auto fold_args = std::make_shared<InOut>();
  auto* fold = cmd->add_subcommand("fold",
                                   "Fold repeated invocations and identical planner iterations into repeat and loop "
                                   "records (lossless for the model)");
  fold->add_option("input", fold_args->in, "Trace file")->required()->check(CLI::ExistingFile);
  fold->add_option("output", fold_args->out, "Folded trace, written atomically")->required();
  fold->callback([fold_args] {
    const core::Trace t = core::read_trace(fold_args->in);
    const core::Trace folded = core::fold_iterations(t);
    write_file_atomically(fold_args->out, core::trace_to_json(folded));
    fmt::print("{} records -> {} records: {}\n", t.invocations.size(), folded.invocations.size(), fold_args->out);
  });

  auto compare_args = std::make_shared<InOut>();
  auto* compare = cmd->add_subcommand(
      "compare",
      "Check that two traces issue the same kernels on the same sizes in the same order (times, launch "
      "shapes and stored bytes aside), e.g. a CPU-backend run against a GPU run; exit 1 where they differ");
  compare->add_option("a", compare_args->in, "Trace file")->required()->check(CLI::ExistingFile);
  compare->add_option("b", compare_args->out, "Trace file")->required()->check(CLI::ExistingFile);
  compare->callback([compare_args] {
    const core::Trace a = core::read_trace(compare_args->in), b = core::read_trace(compare_args->out);
    uint64_t calls = 0;
    const std::vector<core::WorkStep> steps = core::work_sequence(a);
    for (const core::WorkStep& s : steps) calls += s.calls;
    if (const auto difference = core::first_work_difference(a, b)) {
      fmt::print("different work: {}\n", *difference);
      throw CLI::RuntimeError(1);
    }
    fmt::print("same work: {} steps, {} kernel calls\n", steps.size(), calls);
  });

  auto perfetto_args = std::make_shared<InOut>();
  auto* perfetto = cmd->add_subcommand("perfetto", "Export Chrome/Perfetto trace-event JSON (ui.perfetto.dev)");
  perfetto->add_option("input", perfetto_args->in, "Trace file")->required()->check(CLI::ExistingFile);
  perfetto->add_option("output", perfetto_args->out, "Trace-event JSON, written atomically")->required();
  perfetto->callback([perfetto_args] {
    write_file_atomically(perfetto_args->out, core::trace_to_perfetto(core::read_trace(perfetto_args->in)));
    fmt::print("wrote {}\n", perfetto_args->out);
  });
}
VAPR_REGISTER_COMMAND(80, add_trace_command);

}  // namespace vapr::cli
