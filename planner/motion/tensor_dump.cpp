// Tensor dumps for the RTL replay (tensor_dump.h).
#include "vapr/planner/motion/tensor_dump.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "vapr/core/atomic_file.h"
#include "vapr/core/catalog.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/json_fields.h"
#include "vapr/core/provenance.h"

namespace vapr::planner::motion {

TensorDumpManifest parse_tensor_dump_manifest(const nlohmann::json& m, const std::string& file) {
  const JsonFields f(file);
  if (const std::string schema = f.string(m, "", "schema"); schema != kTensorDumpSchema)
    f.fail("/schema", fmt::format("\"{}\" is not {}", schema, kTensorDumpSchema));
  // The dump's files lie in its folder: a plain name, so a manifest cannot point elsewhere.
  auto file_name = [&](const nlohmann::json& j, const std::string& pointer, const std::string& key) {
    const std::string name = f.string(j, pointer, key);
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
        name.find('\0') != std::string::npos)
      f.fail(pointer + "/" + key, fmt::format("\"{}\" is not a file name inside the dump's folder", name));
    return name;
  };
  TensorDumpManifest out;
  if (m.is_object() && m.contains("device")) out.device = f.string(m, "", "device");
  out.values = f.count(m, "", "values", 1);
  if (out.values > (uint64_t{1} << 32))
    f.fail("/values", fmt::format("{} values is more than a dump holds (2^32)", out.values));
  out.inputs = file_name(m, "", "inputs");
  const nlohmann::json& segments = f.member(m, "", "segments");
  if (!segments.is_array()) f.fail("/segments", "expected an array");
  for (size_t i = 0; i < segments.size(); ++i) {
    const std::string at = fmt::format("/segments/{}", i);
    out.segments.push_back({f.string(segments[i], at, "phase"), f.string(segments[i], at, "tensor"),
                            f.count(segments[i], at, "count", 0)});
  }
  const nlohmann::json& formats = f.member(m, "", "formats");
  if (!formats.is_array() || formats.empty())
    f.fail("/formats", "expected a non-empty array (nothing would be compared)");
  for (size_t i = 0; i < formats.size(); ++i) {
    const std::string at = fmt::format("/formats/{}", i);
    out.formats.push_back(
        {f.string(formats[i], at, "name"), f.string(formats[i], at, "format"), file_name(formats[i], at, "file")});
  }
  return out;
}

TensorDump::TensorDump(KernelBackend& backend, int values_per_sample) : backend_(backend), values_(values_per_sample) {
  if (values_per_sample < 1) throw ConfigError(fmt::format("tensor dump: {} values per sample", values_per_sample));
}

void TensorDump::sample(const core::KernelInvocation& call, const KernelContext& ctx, core::Tensor tensor) {
  if (call.attempt != 0 || call.iteration != 1) return;
  if (call.phase != core::Phase::kIk && call.phase != core::Phase::kTrajopt) return;
  const int t = static_cast<int>(tensor);
  const TensorCodec& codec = ctx.plan.codec[0][t];
  if (codec.storage != Storage::kFp32 || !codec.format.is_fp32()) return;
  const std::string phase(core::kPhaseNames[static_cast<int>(call.phase)]);
  const std::string name(core::tensor_name(tensor));
  for (const Segment& s : segments_)
    if (s.phase == phase && s.tensor == name) return;
  const size_t available = static_cast<size_t>(ctx.batch) * static_cast<size_t>(ctx.plan.rows_per_batch[t]) * 4;
  const size_t n = std::min(available, static_cast<size_t>(values_));
  if (n == 0) return;
  Segment s{phase, name, call.kernel, inputs_.size(), n};
  inputs_.resize(inputs_.size() + n);
  const auto* base = static_cast<const unsigned char*>(ctx.tensors.data[t]) + ctx.plan.offset[0][t];
  backend_.download(inputs_.data() + s.offset, base, n * sizeof(uint32_t));
  segments_.push_back(s);
}

void TensorDump::write(const std::filesystem::path& dir, const std::string& device) const {
  if (segments_.empty()) throw Error(fmt::format("tensor dump for {}: no FP32 tensor was sampled", dir.string()));
  const size_t n = inputs_.size();
  auto* in = static_cast<uint32_t*>(backend_.allocate(n * sizeof(uint32_t)));
  auto* out = static_cast<uint32_t*>(backend_.allocate(n * sizeof(uint32_t)));
  backend_.upload(in, inputs_.data(), n * sizeof(uint32_t));
  auto bytes = [](const std::vector<uint32_t>& v) {
    return std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(uint32_t));
  };
  nlohmann::ordered_json manifest;
  manifest["schema"] = kTensorDumpSchema;
  manifest["device"] = device;
  manifest["git_revision"] = git_revision();
  manifest["date"] = utc_timestamp();
  manifest["inputs"] = "inputs.f32";
  manifest["values"] = n;
  for (const Segment& s : segments_)
    manifest["segments"].push_back(
        {{"phase", s.phase}, {"tensor", s.tensor}, {"kernel", s.kernel}, {"offset", s.offset}, {"count", s.count}});
  std::vector<uint32_t> result(n);
  for (const core::NamedFormat& entry : core::kCatalog) {
    backend_.fake_quantize(in, out, n, entry.format);
    backend_.download(result.data(), out, n * sizeof(uint32_t));
    const std::string file = std::string(entry.name) + ".f32";
    write_file_atomically(dir / file, bytes(result));
    manifest["formats"].push_back({{"name", entry.name}, {"file", file}, {"format", core::format_name(entry.format)}});
  }
  backend_.release(in);
  backend_.release(out);
  write_file_atomically(dir / "inputs.f32", bytes(inputs_));
  write_file_atomically(dir / "manifest.json", manifest.dump(1) + "\n");
}

}  // namespace vapr::planner::motion
