// The sharded, resumable check of encoders against a reference over all 2^32 FP32 inputs (and
// the same check on a sample), for any encoder: vapr::core, a Verilated RTL model, a model
// that converts one block into many formats at once.
//
// The 2^32 inputs are 4096 chunks of 2^20 (one sign, ascending magnitude per chunk), visited
// in a strided order (chunk k * 1031 mod 4096) so that a partial run already covers every
// exponent range. A shard i/n restricts a run to the i-th of n contiguous chunk ranges. A state
// file records each target's finished chunks under the target's key and the hash of the sources
// that decide its results; it is locked for the run (flock), rewritten atomically every few
// seconds, merged with the entries of targets this run does not check, and an entry made on
// other sources starts again. Work is spread over threads, each with its own encoder instances
// (simulation models are not thread-safe).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vapr/core/fp_format.h"
#include "vapr/verify/checks.h"

namespace vapr::verify {

inline constexpr uint64_t kExhaustiveChunkBits = 20;
inline constexpr uint64_t kExhaustiveChunk = uint64_t{1} << kExhaustiveChunkBits;
inline constexpr uint32_t kExhaustiveChunks = static_cast<uint32_t>((uint64_t{1} << 32) / kExhaustiveChunk);

/// A model that converts a block of inputs for several outputs in one pass (every slot of a
/// Verilated top, or one re-selected unit). out[o * stride + i] must be written for every o
/// with wanted[o]; the others may be skipped.
class GroupEncoder {
 public:
  virtual ~GroupEncoder() = default;
  /// How many outputs a pass writes (the caller's buffer holds outputs() x stride codes).
  virtual size_t outputs() const = 0;
  virtual void encode(const uint32_t* in, size_t n, const std::vector<uint8_t>& wanted, uint32_t* out,
                      size_t stride) = 0;
};
using GroupFactory = std::function<std::unique_ptr<GroupEncoder>()>;

/// A BatchEncoder seen as a group of one output.
GroupFactory single_output_group(EncoderFactory encoder);

/// The oracle of `format` as a BatchEncoder (fastest on ascending inputs, as chunks are).
EncoderFactory oracle_encoder(const core::FpFormat& format);
/// An external reference as a BatchEncoder (the reference must outlive it).
EncoderFactory reference_encoder(const Reference& reference);

/// One (encoder output, reference) pair under test and its running tally.
struct ExhaustiveTarget {
  std::string key;            ///< unique; the state file's entry key
  std::string encoder;        ///< what is under test, for reports (e.g. "fixed")
  std::string label;          ///< every name the format is known by, for reports
  std::string sources;        ///< hash of what decides the results, the state's "rtl_sources"
  core::FpFormat format;      ///< for same_result (NaN codes of the format are equal)
  size_t group = 0;           ///< index into the groups passed to the run
  size_t output = 0;          ///< output of that group
  EncoderFactory expected;    ///< the reference's codes
  std::string expected_key;   ///< targets with the same non-empty key share one reference pass
  std::vector<uint8_t> done;  ///< exhaustive: per chunk (filled by the run)
  uint64_t inputs = 0;        ///< checked so far, over resumed runs
  uint64_t mismatches = 0;
  double seconds = 0;              ///< worker time; a group's pass is shared among its targets
  std::vector<Mismatch> examples;  ///< the first few
};

struct Shard {
  uint32_t index = 0;
  uint32_t count = 1;
  /// "i/n" with 0 <= i < n <= 4096; throws ConfigError naming `option`.
  static Shard parse(const std::string& text, const std::string& option = "--shard");
  std::string text() const;
  uint32_t first_chunk() const;
  uint32_t last_chunk() const;  ///< exclusive
  uint32_t chunks() const { return last_chunk() - first_chunk(); }
};

struct Progress {
  uint64_t pairs_done = 0;  ///< (chunk, target) pairs finished in this run
  uint64_t pairs_todo = 0;
  double elapsed = 0;        ///< seconds since the run started
  uint64_t conversions = 0;  ///< checked in this run
};

struct ExhaustiveSettings {
  int threads = 1;
  Shard shard;
  std::string state;                              ///< "" = no state file
  std::string state_schema;                       ///< the state file's schema tag
  double time_limit = 0;                          ///< seconds; stop taking new chunks after it (0 = none)
  const std::atomic<bool>* stop = nullptr;        ///< set (e.g. by a signal): finish the current chunks
  std::function<void(const Progress&)> progress;  ///< called every 2 s and at the end, from one thread
};

struct RunSummary {
  double wall_seconds = 0;
  uint64_t conversions = 0;  ///< checked in this run
};

/// Loads the state (when set), checks every chunk of the shard that a target has not finished,
/// saves the state, and returns. Throws ConfigError for a bad state file (naming the file, the
/// entry and the field) or a locked one.
RunSummary run_exhaustive(const std::vector<GroupFactory>& groups, std::vector<ExhaustiveTarget>& targets,
                          const ExhaustiveSettings& settings);

/// The same check on `inputs` (split over `threads`), no state.
RunSummary run_sampled(const std::vector<GroupFactory>& groups, std::vector<ExhaustiveTarget>& targets,
                       const std::vector<uint32_t>& inputs, int threads);

}  // namespace vapr::verify
