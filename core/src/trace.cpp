// Kernel traces: parsing with validation, writing, folding repeats, Perfetto export.
// See trace.h for the schema.
#include "vapr/core/trace.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "vapr/core/document.h"
#include "vapr/core/error.h"

namespace vapr::core {
namespace {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

// Validation helpers: every error names the source and the JSON pointer of the bad value.
class Reader {
 public:
  explicit Reader(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw TraceError(fmt::format("{}: {}: {}", source_, where.empty() ? "/" : where, what));
  }

  void only_keys(const Json& object, const std::string& where, std::initializer_list<std::string_view> keys) const {
    for (const auto& [key, value] : object.items()) {
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
        std::string allowed;
        for (std::string_view k : keys) allowed += (allowed.empty() ? "" : ", ") + std::string(k);
        fail(where + "/" + key, fmt::format("unknown key (expected one of: {})", allowed));
      }
    }
  }
  const Json& required(const Json& object, const std::string& where, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(where, fmt::format("missing required key '{}'", key));
    return *it;
  }
  uint64_t unsigned_int(const Json& value, const std::string& where) const {
    const bool ok = value.is_number_unsigned() || (value.is_number_integer() && value.get<int64_t>() >= 0);
    if (!ok) fail(where, fmt::format("expected an integer >= 0, found {}", value.dump()));
    return value.get<uint64_t>();
  }
  uint32_t unsigned_32(const Json& value, const std::string& where) const {
    const uint64_t v = unsigned_int(value, where);
    if (v > 0xFFFFFFFFull) fail(where, fmt::format("{} does not fit 32 bits", v));
    return static_cast<uint32_t>(v);
  }
  double number(const Json& value, const std::string& where, double lo, double hi) const {
    if (!value.is_number()) fail(where, fmt::format("expected a number, found {}", value.dump()));
    const double v = value.get<double>();
    if (!std::isfinite(v) || v < lo || v > hi) fail(where, fmt::format("{} is outside [{}, {}]", v, lo, hi));
    return v;
  }
  std::string string(const Json& value, const std::string& where) const {
    if (!value.is_string() || value.get<std::string>().empty())
      fail(where, fmt::format("expected a non-empty string, found {}", value.dump()));
    return value.get<std::string>();
  }

 private:
  std::string source_;
};

constexpr double kHuge = 1e300;
constexpr uint64_t kMaxElements = uint64_t{1} << 40;

TensorAccess read_tensor(const Json& j, const std::string& where, const Reader& r) {
  if (!j.is_object()) r.fail(where, "expected an object");
  r.only_keys(j, where, {"name", "access", "elements", "bytes", "nonzero"});
  TensorAccess t;
  const std::string name = r.string(r.required(j, where, "name"), where + "/name");
  const auto it = std::find(kTensorNames.begin(), kTensorNames.end(), name);
  if (it == kTensorNames.end())
    r.fail(where + "/name", fmt::format("unknown tensor '{}' (expected out_spheres, grad_out_spheres, "
                                        "out_vec, closest_pt or closest_pt_swept)",
                                        name));
  t.tensor = static_cast<Tensor>(it - kTensorNames.begin());
  const std::string access = r.string(r.required(j, where, "access"), where + "/access");
  if (access != "read" && access != "write")
    r.fail(where + "/access", fmt::format("'{}' is not read or write", access));
  t.access = access == "read" ? Access::kRead : Access::kWrite;
  // 2^40 values (4 TiB at FP32) is past any GPU's memory; the bound keeps elements x 4 exact.
  t.elements = r.unsigned_int(r.required(j, where, "elements"), where + "/elements");
  if (t.elements > kMaxElements) r.fail(where + "/elements", fmt::format("{} is more than 2^40 values", t.elements));
  t.bytes = r.unsigned_int(r.required(j, where, "bytes"), where + "/bytes");
  if (j.contains("nonzero")) t.nonzero = r.number(j["nonzero"], where + "/nonzero", 0.0, 1.0);
  // A stored tensor needs between 4 bits (E2M1) and 32 bits per value.
  if (t.elements != 0 && (t.bytes * 8 < t.elements * 4 || t.bytes > t.elements * 4 + 64))
    r.fail(where + "/bytes", fmt::format("{} bytes cannot hold {} values of 4 to 32 bits", t.bytes, t.elements));
  return t;
}

std::array<uint32_t, 3> read_shape(const Json& j, const std::string& where, const Reader& r) {
  if (!j.is_array() || j.size() != 3) r.fail(where, "expected [x, y, z]");
  return {r.unsigned_32(j[0], where + "/0"), r.unsigned_32(j[1], where + "/1"), r.unsigned_32(j[2], where + "/2")};
}

KernelInvocation read_invocation(const Json& j, const std::string& where, const Reader& r) {
  if (!j.is_object()) r.fail(where, "expected an object");
  r.only_keys(j, where,
              {"kernel", "phase", "attempt", "iteration", "repeat", "grid", "block", "time_us", "time_us_min",
               "time_us_max", "start_us", "other_read_bytes", "other_write_bytes", "dram_bytes", "l2_hit_rate",
               "lbfgs_pairs", "tensors", "loop"});
  KernelInvocation k;
  k.kernel = r.string(r.required(j, where, "kernel"), where + "/kernel");
  const std::string phase = r.string(r.required(j, where, "phase"), where + "/phase");
  const std::optional<Phase> known = phase_from_name(phase);
  if (!known)
    r.fail(where + "/phase", fmt::format("unknown phase '{}' (expected ik, geometric, trajopt or other)", phase));
  k.phase = *known;
  k.attempt = r.unsigned_32(r.required(j, where, "attempt"), where + "/attempt");
  k.iteration = r.unsigned_32(r.required(j, where, "iteration"), where + "/iteration");
  if (j.contains("repeat")) {
    k.repeat = r.unsigned_32(j["repeat"], where + "/repeat");
    if (k.repeat == 0) r.fail(where + "/repeat", "must be at least 1");
  }
  if (j.contains("loop")) {
    const Json& loop = j["loop"];
    if (!loop.is_array() || loop.size() != 2) r.fail(where + "/loop", "expected [id, count]");
    k.loop_id = r.unsigned_32(loop[0], where + "/loop/0");
    k.loop_count = r.unsigned_32(loop[1], where + "/loop/1");
    if (k.loop_id == 0 || k.loop_count == 0) r.fail(where + "/loop", "id and count must be at least 1");
  }
  if (j.contains("grid")) k.grid = read_shape(j["grid"], where + "/grid", r);
  if (j.contains("block")) k.block = read_shape(j["block"], where + "/block", r);
  k.time_us = r.number(r.required(j, where, "time_us"), where + "/time_us", 0.0, kHuge);
  if (j.contains("time_us_min")) k.time_us_min = r.number(j["time_us_min"], where + "/time_us_min", 0.0, k.time_us);
  if (j.contains("time_us_max")) k.time_us_max = r.number(j["time_us_max"], where + "/time_us_max", k.time_us, kHuge);
  if (j.contains("start_us")) k.start_us = r.number(j["start_us"], where + "/start_us", 0.0, kHuge);
  if (j.contains("other_read_bytes"))
    k.other_read_bytes = r.unsigned_int(j["other_read_bytes"], where + "/other_read_bytes");
  if (j.contains("other_write_bytes"))
    k.other_write_bytes = r.unsigned_int(j["other_write_bytes"], where + "/other_write_bytes");
  if (j.contains("dram_bytes")) k.dram_bytes = r.unsigned_int(j["dram_bytes"], where + "/dram_bytes");
  if (j.contains("l2_hit_rate")) k.l2_hit_rate = r.number(j["l2_hit_rate"], where + "/l2_hit_rate", 0.0, 1.0);
  if (j.contains("lbfgs_pairs")) k.lbfgs_pairs = r.number(j["lbfgs_pairs"], where + "/lbfgs_pairs", 0.0, kHuge);
  if (j.contains("tensors")) {
    const Json& tensors = j["tensors"];
    if (!tensors.is_array()) r.fail(where + "/tensors", "expected an array");
    std::set<std::pair<int, int>> seen;
    for (size_t i = 0; i < tensors.size(); ++i) {
      const std::string at = fmt::format("{}/tensors/{}", where, i);
      const TensorAccess t = read_tensor(tensors[i], at, r);
      if (!seen.insert({static_cast<int>(t.tensor), static_cast<int>(t.access)}).second)
        r.fail(at, fmt::format("tensor '{}' is listed twice with the same access", tensor_name(t.tensor)));
      k.tensors.push_back(t);
    }
  }
  return k;
}

OrderedJson invocation_json(const KernelInvocation& k) {
  OrderedJson j;
  j["kernel"] = k.kernel;
  j["phase"] = kPhaseNames[static_cast<int>(k.phase)];
  j["attempt"] = k.attempt;
  j["iteration"] = k.iteration;
  if (k.repeat != 1) j["repeat"] = k.repeat;
  if (k.loop_id != 0) j["loop"] = {k.loop_id, k.loop_count};
  if (k.grid != std::array<uint32_t, 3>{0, 0, 0}) j["grid"] = k.grid;
  if (k.block != std::array<uint32_t, 3>{0, 0, 0}) j["block"] = k.block;
  j["time_us"] = k.time_us;
  if (k.time_us_min) j["time_us_min"] = *k.time_us_min;
  if (k.time_us_max) j["time_us_max"] = *k.time_us_max;
  if (k.start_us) j["start_us"] = *k.start_us;
  if (k.other_read_bytes) j["other_read_bytes"] = k.other_read_bytes;
  if (k.other_write_bytes) j["other_write_bytes"] = k.other_write_bytes;
  if (k.dram_bytes) j["dram_bytes"] = *k.dram_bytes;
  if (k.l2_hit_rate) j["l2_hit_rate"] = *k.l2_hit_rate;
  if (k.lbfgs_pairs) j["lbfgs_pairs"] = *k.lbfgs_pairs;
  j["tensors"] = OrderedJson::array();
  for (const TensorAccess& t : k.tensors)
    j["tensors"].push_back({{"name", tensor_name(t.tensor)},
                            {"access", t.access == Access::kRead ? "read" : "write"},
                            {"elements", t.elements},
                            {"bytes", t.bytes},
                            {"nonzero", t.nonzero}});
  return j;
}

// Same kernel, launch shape and bytes: only iteration, timing and the L-BFGS pairs held may
// differ (folding keeps their mean, as for the time). Records with measured DRAM bytes stay
// apart (each measurement is its own sample).
bool same_kernel_work(const KernelInvocation& a, const KernelInvocation& b) {
  if (a.kernel != b.kernel || a.phase != b.phase || a.attempt != b.attempt || a.grid != b.grid || a.block != b.block ||
      a.other_read_bytes != b.other_read_bytes || a.other_write_bytes != b.other_write_bytes ||
      a.tensors.size() != b.tensors.size() || a.dram_bytes || b.dram_bytes ||
      a.lbfgs_pairs.has_value() != b.lbfgs_pairs.has_value())
    return false;
  for (size_t i = 0; i < a.tensors.size(); ++i) {
    const TensorAccess& x = a.tensors[i];
    const TensorAccess& y = b.tensors[i];
    // nonzero may differ: the model does not read it, and folding keeps its mean.
    if (x.tensor != y.tensor || x.access != y.access || x.elements != y.elements || x.bytes != y.bytes) return false;
  }
  return true;
}

// Folds `k` (standing for k.repeat invocations) into `into`: times, the tensors' non-zero
// fractions and the L-BFGS pairs held become the mean.
void merge_timing(KernelInvocation& into, const KernelInvocation& k, uint64_t into_weight, uint64_t k_weight) {
  const double wi = static_cast<double>(into_weight), wk = static_cast<double>(k_weight);
  for (size_t i = 0; i < into.tensors.size() && i < k.tensors.size(); ++i)
    into.tensors[i].nonzero = (into.tensors[i].nonzero * wi + k.tensors[i].nonzero * wk) / (wi + wk);
  if (into.lbfgs_pairs && k.lbfgs_pairs) into.lbfgs_pairs = (*into.lbfgs_pairs * wi + *k.lbfgs_pairs * wk) / (wi + wk);
  const double total = into.time_us * static_cast<double>(into_weight) + k.time_us * static_cast<double>(k_weight);
  into.time_us_min = std::min(into.time_us_min.value_or(into.time_us), k.time_us_min.value_or(k.time_us));
  into.time_us_max = std::max(into.time_us_max.value_or(into.time_us), k.time_us_max.value_or(k.time_us));
  into.time_us = total / static_cast<double>(into_weight + k_weight);
}

}  // namespace

uint64_t KernelInvocation::tensor_bytes() const {
  uint64_t total = 0;
  for (const TensorAccess& t : tensors) total += t.bytes;
  return total;
}

std::string Trace::source_field(std::string_view key) const {
  const Json j = Json::parse(source_json);
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::string Trace::source_text(std::string_view key) const {
  const Json j = Json::parse(source_json);
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return "";
  return it->is_string() ? it->get<std::string>() : it->dump();
}

Trace parse_trace(std::string_view text, std::string_view source) {
  const Reader r(source);
  Json root;
  try {
    root = vapr::parse_json(text, source);
  } catch (const ConfigError& e) {
    throw TraceError(e.what());
  }
  if (!root.is_object()) r.fail("", "expected an object with keys schema, source, precision, invocations");
  r.only_keys(root, "", {"schema", "source", "precision", "invocations"});
  const Json& schema = r.required(root, "", "schema");
  if (!schema.is_string() || schema.get<std::string>() != kTraceSchema)
    r.fail("/schema", fmt::format("{} is not supported (expected \"{}\")", schema.dump(), kTraceSchema));
  Trace trace;
  if (root.contains("source")) {
    if (!root["source"].is_object()) r.fail("/source", "expected an object");
    trace.source_json = root["source"].dump();
  }
  if (root.contains("precision")) {
    if (!root["precision"].is_object()) r.fail("/precision", "expected an object");
    trace.precision_json = root["precision"].dump();
  }
  const Json& invocations = r.required(root, "", "invocations");
  if (!invocations.is_array()) r.fail("/invocations", "expected an array");
  trace.invocations.reserve(invocations.size());
  std::set<uint32_t> finished_loops;
  for (size_t i = 0; i < invocations.size(); ++i) {
    const std::string where = fmt::format("/invocations/{}", i);
    KernelInvocation k = read_invocation(invocations[i], where, r);
    const KernelInvocation* previous = trace.invocations.empty() ? nullptr : &trace.invocations.back();
    if (previous && previous->loop_id != 0 && previous->loop_id != k.loop_id) finished_loops.insert(previous->loop_id);
    if (k.loop_id != 0) {
      if (finished_loops.count(k.loop_id))
        r.fail(where + "/loop",
               fmt::format("loop {} resumes after other records (a loop is one contiguous run)", k.loop_id));
      if (previous && previous->loop_id == k.loop_id && previous->loop_count != k.loop_count)
        r.fail(where + "/loop",
               fmt::format("loop {} has count {} here and {} before", k.loop_id, k.loop_count, previous->loop_count));
    }
    trace.invocations.push_back(std::move(k));
  }
  return trace;
}

Trace read_trace(const std::filesystem::path& path) {
  std::string text;
  try {
    text = vapr::read_text_file(path);  // .gz too: measured traces are committed compressed
  } catch (const ConfigError& e) {
    throw TraceError(e.what());
  }
  return parse_trace(text, path.string());
}

bool is_trace_file_name(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  return name.ends_with(".trace.json") || name.ends_with(".trace.json.gz");
}

std::string trace_to_json(const Trace& trace) {
  std::string out =
      fmt::format("{{\n\"schema\": \"{}\",\n\"source\": {},\n", kTraceSchema, Json::parse(trace.source_json).dump());
  if (!trace.precision_json.empty())
    out += fmt::format("\"precision\": {},\n", Json::parse(trace.precision_json).dump());
  out += "\"invocations\": [\n";
  for (size_t i = 0; i < trace.invocations.size(); ++i)
    out += invocation_json(trace.invocations[i]).dump() + (i + 1 < trace.invocations.size() ? ",\n" : "\n");
  out += "]\n}\n";
  return out;
}

Trace fold_repeats(const Trace& trace) {
  Trace out;
  out.source_json = trace.source_json;
  out.precision_json = trace.precision_json;
  for (const KernelInvocation& k : trace.invocations) {
    if (!out.invocations.empty()) {
      KernelInvocation& last = out.invocations.back();
      // A folded count must fit `repeat` (32 bits): past that, a new record starts (lossless).
      if (last.loop_id == k.loop_id && same_kernel_work(last, k) && uint64_t{last.repeat} + k.repeat <= 0xFFFFFFFFull) {
        merge_timing(last, k, last.repeat, k.repeat);
        last.repeat += k.repeat;
        continue;
      }
    }
    out.invocations.push_back(k);
  }
  return out;
}

Trace fold_iterations(const Trace& trace) {
  const Trace flat = fold_repeats(trace);
  // Split into iterations: maximal runs sharing (phase, attempt, iteration), loops kept whole.
  std::vector<std::vector<KernelInvocation>> groups;
  for (const KernelInvocation& k : flat.invocations) {
    const bool same_group = !groups.empty() && [&] {
      const KernelInvocation& p = groups.back().back();
      if (p.loop_id != 0 || k.loop_id != 0) return p.loop_id == k.loop_id;
      return p.phase == k.phase && p.attempt == k.attempt && p.iteration == k.iteration;
    }();
    if (!same_group) groups.emplace_back();
    groups.back().push_back(k);
  }
  auto same_group_work = [](const std::vector<KernelInvocation>& a, const std::vector<KernelInvocation>& b) {
    if (a.size() != b.size() || a[0].loop_id != 0 || b[0].loop_id != 0) return false;
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i].repeat != b[i].repeat || !same_kernel_work(a[i], b[i])) return false;
    return true;
  };
  Trace out;
  out.source_json = trace.source_json;
  out.precision_json = trace.precision_json;
  uint32_t next_id = 1;
  for (const KernelInvocation& k : flat.invocations) next_id = std::max(next_id, k.loop_id + 1);
  for (size_t g = 0; g < groups.size();) {
    size_t end = g + 1;
    while (end < groups.size() && same_group_work(groups[g], groups[end])) ++end;
    std::vector<KernelInvocation> body = groups[g];
    if (end - g > 1) {
      for (size_t i = 0; i < body.size(); ++i) {
        for (size_t h = g + 1; h < end; ++h) merge_timing(body[i], groups[h][i], h - g, 1);
        body[i].loop_id = next_id;
        body[i].loop_count = static_cast<uint32_t>(end - g);
      }
      ++next_id;
    }
    for (KernelInvocation& k : body) out.invocations.push_back(std::move(k));
    g = end;
  }
  return out;
}

std::vector<WorkStep> work_sequence(const Trace& trace) {
  std::vector<WorkStep> steps;
  auto add = [&steps](const KernelInvocation& k, uint64_t calls) {
    WorkStep s{k.kernel, k.phase, k.attempt, {}, k.other_read_bytes, k.other_write_bytes, calls};
    for (const TensorAccess& t : k.tensors) s.tensors.push_back({t.tensor, t.access, t.elements});
    if (!steps.empty() && steps.back().same_work(s)) {
      steps.back().calls += calls;
      return;
    }
    steps.push_back(std::move(s));
  };
  const std::vector<KernelInvocation>& records = trace.invocations;
  for (size_t i = 0; i < records.size();) {
    size_t end = i + 1;
    if (records[i].loop_id != 0)
      while (end < records.size() && records[end].loop_id == records[i].loop_id) ++end;
    const bool single = end == i + 1;  // a one-record loop is one run of calls
    for (uint32_t pass = 0; pass < (single ? 1u : records[i].loop_count); ++pass)
      for (size_t r = i; r < end; ++r) add(records[r], single ? records[r].count() : records[r].repeat);
    i = end;
  }
  return steps;
}

bool WorkStep::same_work(const WorkStep& o) const {
  if (kernel != o.kernel || phase != o.phase || attempt != o.attempt || other_read_bytes != o.other_read_bytes ||
      other_write_bytes != o.other_write_bytes || tensors.size() != o.tensors.size())
    return false;
  for (size_t i = 0; i < tensors.size(); ++i)
    if (tensors[i].tensor != o.tensors[i].tensor || tensors[i].access != o.tensors[i].access ||
        tensors[i].elements != o.tensors[i].elements)
      return false;
  return true;
}

std::optional<std::string> first_work_difference(const Trace& a, const Trace& b) {
  const std::vector<WorkStep> x = work_sequence(a), y = work_sequence(b);
  auto describe = [](const WorkStep& s) {
    uint64_t elements = 0;
    for (const WorkStep::Tensor& t : s.tensors) elements += t.elements;
    return fmt::format("{} {} attempt {} x{} ({} tensor values, {} other bytes)",
                       kPhaseNames[static_cast<int>(s.phase)], s.kernel, s.attempt, s.calls, elements,
                       s.other_read_bytes + s.other_write_bytes);
  };
  const size_t n = std::min(x.size(), y.size());
  for (size_t i = 0; i < n; ++i)
    if (!x[i].same_work(y[i]) || x[i].calls != y[i].calls)
      return fmt::format("step {}: {} | {}", i, describe(x[i]), describe(y[i]));
  if (x.size() != y.size())
    return fmt::format("step {}: {} | {}", n, n < x.size() ? describe(x[n]) : "(end)",
                       n < y.size() ? describe(y[n]) : "(end)");
  return std::nullopt;
}

std::string trace_to_perfetto(const Trace& trace) {
  OrderedJson events = OrderedJson::array();
  for (size_t p = 0; p < kPhaseNames.size(); ++p)
    events.push_back({{"name", "thread_name"},
                      {"ph", "M"},
                      {"pid", 1},
                      {"tid", p},
                      {"args", {{"name", std::string(kPhaseNames[p])}}}});
  // Loops are expanded pass by pass (each pass with the records' mean times) unless that would
  // exceed kMaxEvents; then each record becomes one event spanning all its passes.
  constexpr uint64_t kMaxEvents = 500000;
  uint64_t expanded = 0;
  for (const KernelInvocation& k : trace.invocations) expanded += k.loop_count;
  const bool expand = expanded <= kMaxEvents;
  double clock = 0;
  auto emit = [&](const KernelInvocation& k, uint64_t passes, uint32_t pass) {
    const double start = (pass == 0 && k.start_us) ? *k.start_us : clock;
    const double duration = k.time_us * static_cast<double>(k.repeat * passes);
    OrderedJson args = {{"attempt", k.attempt},
                        {"iteration", k.iteration + pass},
                        {"repeat", k.repeat},
                        {"loop_count", k.loop_count},
                        {"tensor_bytes", k.tensor_bytes()}};
    for (const TensorAccess& t : k.tensors)
      args[fmt::format("{}.{}", tensor_name(t.tensor), t.access == Access::kRead ? "read" : "write")] = t.bytes;
    events.push_back({{"name", k.kernel},
                      {"cat", std::string(kPhaseNames[static_cast<int>(k.phase)])},
                      {"ph", "X"},
                      {"ts", start},
                      {"dur", duration},
                      {"pid", 1},
                      {"tid", static_cast<int>(k.phase)},
                      {"args", args}});
    clock = start + duration;
  };
  const std::vector<KernelInvocation>& records = trace.invocations;
  for (size_t i = 0; i < records.size();) {
    size_t end = i + 1;
    if (records[i].loop_id != 0)
      while (end < records.size() && records[end].loop_id == records[i].loop_id) ++end;
    const uint32_t passes = expand ? records[i].loop_count : 1;
    for (uint32_t pass = 0; pass < passes; ++pass)
      for (size_t r = i; r < end; ++r) emit(records[r], expand ? 1 : records[r].loop_count, pass);
    i = end;
  }
  OrderedJson out = {{"displayTimeUnit", "ns"}, {"traceEvents", events}};
  return out.dump() + "\n";
}

}  // namespace vapr::core
