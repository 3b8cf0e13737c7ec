// Synthetic evaluator, state file and cached front end of the format search (evaluator.h).
#include "vapr/planner/search/evaluator.h"

#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>

#include "vapr/core/atomic_file.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"

namespace vapr::planner::search {

inline constexpr const char* kStateSchema = "vapr.search-state/1";

void FunctionEvaluator::evaluate(const std::vector<Genome>& batch, const EvaluationDone& done,
                                 const StopRequested& stop) {
  for (size_t i = 0; i < batch.size(); ++i) {
    if (stop && stop()) return;
    ++calls_;
    done(i, Evaluation{successes_(batch[i]), problems_, 0.0, work_us_ ? work_us_(batch[i]) : 0.0});
  }
}

double evaluations_per_second(const std::vector<RunRecord>& runs) {
  int evaluations = 0;
  double seconds = 0;
  for (const RunRecord& r : runs) {
    evaluations += r.new_evaluations;
    seconds += r.evaluation_s;
  }
  return seconds > 0 ? evaluations / seconds : 0.0;
}

nlohmann::json run_json(const RunRecord& r) {
  nlohmann::json j{
      {"new", r.new_evaluations}, {"evaluation_s", r.evaluation_s}, {"device", r.device}, {"workers", r.workers}};
  if (r.ranks > 1) j["ranks"] = r.ranks;
  return j;
}

namespace {

using nlohmann::json;

const json& field(const json& object, const char* key, const std::string& where, const std::string& file) {
  if (!object.is_object() || !object.contains(key))
    throw ConfigError(fmt::format("state {}: field {}.{} missing", file, where, key));
  return object.at(key);
}

int integer_field(const json& object, const char* key, const std::string& where, const std::string& file, int min) {
  const json& v = field(object, key, where, file);
  if (!v.is_number_integer() || v.get<long long>() < min || v.get<long long>() > 1'000'000'000)
    throw ConfigError(
        fmt::format("state {}: field {}.{}: expected an integer >= {}, found {}", file, where, key, min, v.dump()));
  return v.get<int>();
}

double seconds_field(const json& object, const char* key, const std::string& where, const std::string& file) {
  const json& v = field(object, key, where, file);
  if (!v.is_number() || !(v.get<double>() >= 0))
    throw ConfigError(fmt::format("state {}: field {}.{}: expected a number >= 0", file, where, key));
  return v.get<double>();
}

std::string string_field(const json& object, const char* key, const std::string& where, const std::string& file) {
  const json& v = field(object, key, where, file);
  if (!v.is_string()) throw ConfigError(fmt::format("state {}: field {}.{}: expected a string", file, where, key));
  return v.get<std::string>();
}

}  // namespace

EvaluationCache::EvaluationCache(std::filesystem::path path, json settings)
    : path_(std::move(path)), settings_(settings.is_null() ? json::object() : std::move(settings)) {
  if (path_.empty()) return;
  if (std::filesystem::exists(path_) && !std::filesystem::is_regular_file(path_))
    throw ConfigError(fmt::format("state {}: not a regular file", path_.string()));
  lock_ = std::make_unique<FileLock>(path_);
  if (!std::filesystem::exists(path_)) return;
  const std::string file = path_.string();
  const json j = vapr::read_json_file(path_);
  if (!j.is_object()) throw ConfigError(fmt::format("state {}: expected a JSON object", file));
  const json& schema = field(j, "schema", "", file);
  if (schema != kStateSchema)
    throw ConfigError(
        fmt::format("state {}: field schema: expected \"{}\", found {}", file, kStateSchema, schema.dump()));
  const json& stored = field(j, "settings", "", file);
  if (!stored.is_object()) throw ConfigError(fmt::format("state {}: field settings: expected an object", file));
  for (const auto& [key, value] : settings_.items())
    if (!stored.contains(key) || stored.at(key) != value)
      throw ConfigError(
          fmt::format("state {}: field settings.{}: stored {}, this run {} (another --state file, or "
                      "the same settings, is needed)",
                      file, key, stored.contains(key) ? stored.at(key).dump() : "nothing", value.dump()));
  for (const auto& [key, value] : stored.items())
    if (!settings_.contains(key))
      throw ConfigError(fmt::format("state {}: field settings.{}: unknown setting {}", file, key, value.dump()));
  const json& envs = field(j, "environments", "", file);
  if (!envs.is_object()) throw ConfigError(fmt::format("state {}: field environments: expected an object", file));
  for (const auto& [env, entry] : envs.items()) {
    const json& list = field(entry, "evaluations", "environments." + env, file);
    if (!list.is_array())
      throw ConfigError(fmt::format("state {}: field environments.{}.evaluations: expected an array", file, env));
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string where = fmt::format("environments.{}.evaluations[{}]", env, i);
      const json& e = list[i];
      const Genome g = parse_genome_key(string_field(e, "config", where, file),
                                        fmt::format("state {}: field {}.config", file, where));
      Evaluation ev;
      ev.problems = integer_field(e, "problems", where, file, 1);
      ev.successes = integer_field(e, "successes", where, file, 0);
      if (ev.successes > ev.problems)
        throw ConfigError(fmt::format("state {}: field {}.successes: {} is more than problems ({})", file, where,
                                      ev.successes, ev.problems));
      ev.seconds = seconds_field(e, "seconds", where, file);
      if (e.contains("work_us")) ev.work_us = seconds_field(e, "work_us", where, file);
      envs_[env][genome_key(g)] = ev;
    }
    if (!entry.contains("runs")) continue;
    const json& runs = entry.at("runs");
    if (!runs.is_array())
      throw ConfigError(fmt::format("state {}: field environments.{}.runs: expected an array", file, env));
    for (size_t i = 0; i < runs.size(); ++i) {
      const std::string where = fmt::format("environments.{}.runs[{}]", env, i);
      RunRecord run;
      run.new_evaluations = integer_field(runs[i], "new", where, file, 0);
      run.workers = integer_field(runs[i], "workers", where, file, 1);
      run.evaluation_s = seconds_field(runs[i], "evaluation_s", where, file);
      run.device = string_field(runs[i], "device", where, file);
      if (runs[i].contains("ranks")) run.ranks = integer_field(runs[i], "ranks", where, file, 1);
      runs_[env].push_back(run);
    }
  }
}

const Evaluation* EvaluationCache::find(const std::string& env, const Genome& genome) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto e = envs_.find(env);
  if (e == envs_.end()) return nullptr;
  const auto it = e->second.find(genome_key(genome));
  return it == e->second.end() ? nullptr : &it->second;
}

size_t EvaluationCache::size(const std::string& env) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto e = envs_.find(env);
  return e == envs_.end() ? 0 : e->second.size();
}

void EvaluationCache::store(const std::string& env, const Genome& genome, const Evaluation& evaluation) {
  std::lock_guard<std::mutex> lock(mutex_);
  envs_[env][genome_key(genome)] = evaluation;
  save();
}

void EvaluationCache::add_run(const std::string& env, const RunRecord& run) {
  std::lock_guard<std::mutex> lock(mutex_);
  runs_[env].push_back(run);
  save();
}

std::vector<RunRecord> EvaluationCache::runs(const std::string& env) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = runs_.find(env);
  return it == runs_.end() ? std::vector<RunRecord>{} : it->second;
}

void EvaluationCache::save() const {
  if (path_.empty()) return;
  json j;
  j["schema"] = kStateSchema;
  j["settings"] = settings_;
  j["environments"] = json::object();
  for (const auto& [env, evaluations] : envs_) {
    json list = json::array();
    for (const auto& [key, e] : evaluations) {
      list.push_back({{"config", key}, {"successes", e.successes}, {"problems", e.problems}, {"seconds", e.seconds}});
      if (e.work_us > 0) list.back()["work_us"] = e.work_us;
    }
    j["environments"][env]["evaluations"] = list;
  }
  for (const auto& [env, runs] : runs_) {
    json list = json::array();
    for (const RunRecord& r : runs) list.push_back(run_json(r));
    json& entry = j["environments"][env];
    if (!entry.contains("evaluations")) entry["evaluations"] = json::array();
    entry["runs"] = list;
  }
  write_file_atomically(path_, j.dump(1) + "\n");
}

CachedEvaluator::CachedEvaluator(ConfigEvaluator& inner, EvaluationCache& cache, std::string env, StopRequested stop,
                                 std::function<void(const std::string&)> progress)
    : inner_(inner), cache_(cache), env_(std::move(env)), stop_(std::move(stop)), progress_(std::move(progress)) {}

std::vector<Evaluation> CachedEvaluator::evaluate(const std::vector<Genome>& batch) {
  std::vector<Genome> misses;
  std::set<Genome> queued;
  for (const Genome& g : batch) {
    if (seen_.count(g) || queued.count(g)) continue;
    if (const Evaluation* e = cache_.find(env_, g)) {
      seen_[g] = *e;
      ++cached_;
      continue;
    }
    queued.insert(g);
    misses.push_back(g);
  }
  if (!misses.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    std::mutex m;
    inner_.evaluate(
        misses,
        [&](size_t i, const Evaluation& e) {
          std::lock_guard<std::mutex> lock(m);
          cache_.store(env_, misses[i], e);
          seen_[misses[i]] = e;
          ++new_;
          const auto now = std::chrono::steady_clock::now();
          const double wall = seconds_ + std::chrono::duration<double>(now - t0).count();
          if (!progress_) return;
          // k of at most N, elapsed, and the rest at this run's rate of new evaluations (an
          // upper bound: configurations the state already holds come back at once).
          const int done = new_ + cached_;
          std::string of, left;
          if (expected_ > 0) {
            of = fmt::format(" of <= {}", std::max(expected_, done));
            if (new_ > 0) left = fmt::format(", <= {:.0f} s left", std::max(0, expected_ - done) * wall / new_);
          }
          progress_(
              fmt::format("[{}] evaluation {}{} ({} new, {} cached): {} {}/{} in {:.1f} s; {:.0f} s elapsed{}, "
                          "{:.3f} evaluations/s",
                          env_, done, of, new_, cached_, genome_key(misses[i]), e.successes, e.problems, e.seconds,
                          std::chrono::duration<double>(now - start_).count(), left, wall > 0 ? new_ / wall : 0.0));
        },
        stop_);
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  std::vector<Evaluation> out;
  size_t missing = 0;
  for (const Genome& g : batch) {
    const auto it = seen_.find(g);
    if (it == seen_.end()) {
      ++missing;
      continue;
    }
    out.push_back(it->second);
  }
  if (missing > 0)
    throw SearchStopped(
        fmt::format("{}: stopped with {} of {} configurations of a batch not evaluated", env_, missing, batch.size()));
  return out;
}

}  // namespace vapr::planner::search
