// plan-bench and the search over MPI ranks as a user runs them (mpirun, CPU backend,
// oversubscribed on this machine's cores), against the same command in one rank: the report
// and the search's answers and state file are the same but for times; a search whose rank is
// killed resumes from rank 0's state file; ranks that disagree on their inputs all stop with
// an error saying what differs. Built only where MPI is.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/run_command.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using vapr::test::CommandResult;
using vapr::test::run_command;

const std::string kVapr = VAPR_BINARY;
const std::string kRepo = VAPR_SOURCE_DIR;

// CI and the GPU machine run as root, which Open MPI refuses unless told twice.
std::string mpirun(int ranks) {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + std::string(VAPR_MPIEXEC) + " -np " +
         std::to_string(ranks) + " --oversubscribe ";
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("vapr_mpi_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  json j;
  if (in) in >> j;
  return j;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"')
        quoted = !quoted;
      else if (c == ',' && !quoted) {
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

size_t count(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// --- plan-bench -------------------------------------------------------------------------------

const std::string kBenchArgs =
    " plan-bench --dataset " + kRepo +
    "/data/mbm/mb_set.json --backend cpu --envs box_panda bookshelf_small_panda --problems 3 --ik-seeds 16 "
    "--to-seeds 2 --ik-iterations 20 --to-iterations 20 --attempts 1 --formats json,csv,md";

// The JSON report without what differs between runs of the same work: times, ranks, warm-ups.
json comparable_bench(json j) {
  j.erase("ranks");
  j.erase("warm_up_ms");
  for (json& s : j.at("summaries")) s.erase("time_ms");
  for (auto& [run, phases] : j.at("profiles").items())
    for (auto& [phase, p] : phases.items()) {
      p.erase("ms");
      for (auto& [kernel, k] : p.at("kernels").items()) k.erase("ms");
    }
  return j;
}

// The CSV without its time columns.
std::vector<std::vector<std::string>> comparable_rows(std::vector<std::vector<std::string>> rows) {
  const std::set<std::string> times = {"planning_ms", "ik_ms", "geometric_ms", "trajopt_ms"};
  std::set<size_t> drop;
  for (size_t i = 0; i < rows.at(0).size(); ++i)
    if (times.count(rows[0][i])) drop.insert(i);
  EXPECT_EQ(drop.size(), times.size());
  for (auto& row : rows) {
    std::vector<std::string> kept;
    for (size_t i = 0; i < row.size(); ++i)
      if (!drop.count(i)) kept.push_back(row[i]);
    row = kept;
  }
  return rows;
}

TEST(Mpi, PlanBenchOnTwoRanksWritesTheReportOfOneProcess) {
  const fs::path dir = fresh_dir("plan_bench");
  const CommandResult alone = run_command(kVapr + kBenchArgs + " --out " + (dir / "alone").string() + " 2>&1");
  ASSERT_EQ(alone.exit_code, 0) << alone.out;
  const CommandResult one = run_command(mpirun(1) + kVapr + kBenchArgs + " --out " + (dir / "one").string() + " 2>&1");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const CommandResult two = run_command(mpirun(2) + kVapr + kBenchArgs + " --out " + (dir / "two").string() + " 2>&1");
  ASSERT_EQ(two.exit_code, 0) << two.out;

  const json reference = read_json(dir / "alone.json");
  ASSERT_EQ(reference.at("summaries").size(), 3u);  // two environments and "all"
  EXPECT_EQ(reference.at("summaries").at(2).at("problems"), 6);
  EXPECT_GT(reference.at("summaries").at(2).at("success"), 0) << "a benchmark that plans nothing compares little";
  EXPECT_EQ(reference.at("ranks"), 1);
  EXPECT_EQ(read_json(dir / "one.json").at("ranks"), 1);
  EXPECT_EQ(read_json(dir / "two.json").at("ranks"), 2);
  EXPECT_EQ(comparable_bench(read_json(dir / "one.json")), comparable_bench(reference));
  EXPECT_EQ(comparable_bench(read_json(dir / "two.json")), comparable_bench(reference));
  const auto rows = comparable_rows(read_csv(dir / "alone.csv"));
  ASSERT_EQ(rows.size(), 7u);  // header and six problems, in the benchmark's order
  EXPECT_EQ(rows[1][1], "box_panda");
  EXPECT_EQ(rows[4][1], "bookshelf_small_panda");
  EXPECT_EQ(comparable_rows(read_csv(dir / "one.csv")), rows);
  EXPECT_EQ(comparable_rows(read_csv(dir / "two.csv")), rows);
  EXPECT_NE(read_json(dir / "two.json").dump().find("\"device\""), std::string::npos);

  // One table on stdout and progress lines of rank 0's share only (positions 0, 2, 4 of six).
  EXPECT_EQ(count(two.out, "# plan-bench:"), 1u) << two.out;
  EXPECT_EQ(count(two.out, " of 3, "), 3u) << two.out;
  EXPECT_EQ(count(two.out, " of 6, "), 0u) << two.out;
  EXPECT_NE(two.out.find("Planned by 2 MPI ranks"), std::string::npos) << two.out;
  EXPECT_EQ(count(alone.out, " of 6, "), 6u) << alone.out;
  fs::remove_all(dir);
}

TEST(Mpi, PlanBenchTraceCaptureNeedsOneProcess) {
  const fs::path dir = fresh_dir("plan_bench_trace");
  const CommandResult r =
      run_command(mpirun(2) + kVapr + kBenchArgs + " --trace-dir " + (dir / "traces").string() + " 2>&1");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_EQ(count(r.out,
                  "vapr: error: plan-bench: --trace-dir captures one trace per run and environment in one "
                  "process; run it without mpirun"),
            2u)
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "traces"));
  fs::remove_all(dir);
}

// --- inputs -------------------------------------------------------------------------------------

// Each rank in its own folder with its own mb.json: the command lines are the same, the
// datasets are not (rank 1's has one more byte).
TEST(Mpi, RanksThatDisagreeOnTheDatasetStopWithAnError) {
  const fs::path dir = fresh_dir("inputs");
  for (const char* rank : {"0", "1"}) {
    fs::create_directories(dir / rank);
    fs::copy_file(kRepo + "/data/mbm/mb_set.json", dir / rank / "mb.json");
  }
  std::ofstream(dir / "1" / "mb.json", std::ios::app) << "\n";
  for (const std::string& command :
       {std::string(" plan-bench --dataset mb.json --backend cpu --envs box_panda --problems 1 --quiet"),
        std::string(" search --dataset mb.json --env box_panda --problems 1 --population 8 --evals 8 --quiet")}) {
    const CommandResult r = run_command(mpirun(2) + "sh -c 'cd " + dir.string() + "/$OMPI_COMM_WORLD_RANK && exec " +
                                        kVapr + command + "' 2>&1");
    EXPECT_NE(r.exit_code, 0) << r.out;
    // Every rank says so, and only the dataset differs.
    EXPECT_EQ(count(r.out, "vapr: error: the 2 ranks disagree on their inputs: dataset mb.json (rank 0: fnv1a64:"), 2u)
        << command << "\n"
        << r.out;
    EXPECT_EQ(count(r.out, "; rank 1: fnv1a64:"), 2u) << r.out;
    EXPECT_EQ(count(r.out, "command line ("), 0u) << r.out;
    EXPECT_EQ(count(r.out, "binary ("), 0u) << r.out;
  }
  // A dataset that a rank cannot read: every rank names that rank and the file.
  fs::remove(dir / "1" / "mb.json");
  const CommandResult r = run_command(mpirun(2) + "sh -c 'cd " + dir.string() + "/$OMPI_COMM_WORLD_RANK && exec " +
                                      kVapr + " plan-bench --dataset mb.json --envs box_panda --quiet' 2>&1");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_EQ(count(r.out, "vapr: error: rank 1 of 2 could not read its inputs: mb.json: cannot open"), 2u) << r.out;
  fs::remove_all(dir);
}

#if VAPR_WITH_SEARCH
// --- search -------------------------------------------------------------------------------------

// The tiny search of the CPU suite (two problems, so a configuration's plans are split over
// the ranks).
std::string search_args(const fs::path& out) {
  return " search --env bookshelf_small_panda --problems 2 --ik-seeds 16 --to-seeds 2 --attempts 1 --ik-iterations 30 "
         "--to-iterations 30 --population 8 --evals 8 --workers 1 --out " +
         out.string();
}

// A state file's evaluations without their times: configuration -> successes, problems, work.
json evaluations_of(const fs::path& state) {
  json out = json::object();
  const json j = read_json(state);
  for (const json& e : j.at("environments").at("bookshelf_small_panda").at("evaluations"))
    out[e.at("config").get<std::string>()] = {e.at("successes"), e.at("problems"), e.value("work_us", 0.0)};
  return out;
}

// What the search found: baseline, phase 1, phase 2's count, the answer and the front.
json answers_of(const fs::path& report) {
  const json j = read_json(report);
  json out{{"baseline", j.at("baseline")},
           {"phase1", j.at("phase1")},
           {"best", j.at("best")},
           {"pareto", j.at("pareto")},
           {"fitness", j.at("nsga").at("fitness_evaluations")},
           {"configurations", j.at("evaluations").at("configurations")}};
  out["baseline"].erase("seconds");
  out["best"].erase("seconds");
  for (json& p : out["pareto"]) p.erase("seconds");
  return out;
}

TEST(Mpi, SearchOnTwoRanksFindsWhatOneProcessFinds) {
  const fs::path dir = fresh_dir("search");
  const CommandResult one = run_command(mpirun(1) + kVapr + search_args(dir / "one") + " 2>&1");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const CommandResult two = run_command(mpirun(2) + kVapr + search_args(dir / "two") + " 2>&1");
  ASSERT_EQ(two.exit_code, 0) << two.out;

  const json reference = evaluations_of(dir / "one" / "search_state.json");
  EXPECT_GT(reference.size(), 20u);
  EXPECT_EQ(evaluations_of(dir / "two" / "search_state.json"), reference);
  EXPECT_EQ(answers_of(dir / "two" / "bookshelf_small_panda.json"),
            answers_of(dir / "one" / "bookshelf_small_panda.json"));
  std::ifstream one_yaml(dir / "one" / "bookshelf_small_panda.yaml"),
      two_yaml(dir / "two" / "bookshelf_small_panda.yaml");
  std::stringstream a, b;
  a << one_yaml.rdbuf();
  b << two_yaml.rdbuf();
  EXPECT_EQ(a.str().substr(a.str().find('\n')), b.str().substr(b.str().find('\n')));  // the comment names the run
  // The run records say who evaluated; progress and tables come from rank 0 only.
  const json state = read_json(dir / "two" / "search_state.json");
  EXPECT_EQ(state.at("environments").at("bookshelf_small_panda").at("runs").at(0).at("ranks"), 2);
  EXPECT_EQ(read_json(dir / "two" / "bookshelf_small_panda.json").at("ranks"), 2);
  EXPECT_EQ(count(two.out, "# vapr search:"), 1u) << two.out;
  EXPECT_EQ(count(two.out, "worker(s) on each of 2 MPI ranks; 0 evaluations cached"), 1u) << two.out;
  EXPECT_EQ(count(two.out, "[bookshelf_small_panda] done: best"), 1u) << two.out;
  fs::remove_all(dir);
}

// Rank 1 killed mid-search (mpirun then ends the job): the state file holds every evaluation
// finished by then, and the same command resumes from it to the answer of one process.
TEST(Mpi, SearchResumesAfterARankIsKilled) {
  const fs::path dir = fresh_dir("search_killed");
  const CommandResult one = run_command(mpirun(1) + kVapr + search_args(dir / "one") + " --quiet 2>&1");
  ASSERT_EQ(one.exit_code, 0) << one.out;

  const fs::path out = dir / "two", state = out / "search_state.json";
  const std::string ranks_cmd = mpirun(2) + "sh -c 'echo $$ > " + dir.string() + "/pid.$OMPI_COMM_WORLD_RANK && exec " +
                                kVapr + search_args(out) + " --quiet'";
  ASSERT_EQ(
      std::system(("(" + ranks_cmd + " > " + dir.string() + "/log 2>&1; echo $? > " + dir.string() + "/rc) &").c_str()),
      0);
  size_t before_kill = 0;
  for (int i = 0; i < 1200 && before_kill < 4; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(state)) {
      try {
        before_kill = evaluations_of(state).size();
      } catch (const std::exception&) {}  // read while being replaced: try again
    }
  }
  ASSERT_GE(before_kill, 4u) << "the distributed search stored no evaluations in 60 s";
  std::ifstream pid_file(dir / "pid.1");
  std::string pid;
  pid_file >> pid;
  ASSERT_FALSE(pid.empty());
  ASSERT_EQ(std::system(("kill -9 " + pid).c_str()), 0);
  for (int i = 0; i < 1200 && !fs::exists(dir / "rc"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(dir / "rc")) << "mpirun did not end after its rank 1 was killed";
  std::ifstream rc_file(dir / "rc");
  int rc = 0;
  rc_file >> rc;
  EXPECT_NE(rc, 0);
  const json kept = evaluations_of(state);
  ASSERT_GE(kept.size(), before_kill);
  ASSERT_LT(kept.size(), evaluations_of(dir / "one" / "search_state.json").size())
      << "killed too late to test a resume";

  const CommandResult resumed = run_command(mpirun(2) + kVapr + search_args(out) + " 2>&1");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("; " + std::to_string(kept.size()) + " evaluations cached"), std::string::npos)
      << resumed.out;
  EXPECT_EQ(read_json(out / "bookshelf_small_panda.json").at("evaluations").at("cached"), kept.size());
  EXPECT_EQ(evaluations_of(state), evaluations_of(dir / "one" / "search_state.json"));
  EXPECT_EQ(answers_of(out / "bookshelf_small_panda.json"), answers_of(dir / "one" / "bookshelf_small_panda.json"));
  fs::remove_all(dir);
}
#endif

}  // namespace
