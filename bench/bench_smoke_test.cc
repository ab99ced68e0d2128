// Smoke test of the benchmark suite: one tiny run of build/quadmr_bench
// (--benchmark_min_time=0.001, a short calibration) into a temporary JSON file, then
// checks on what it wrote.  Nothing here asserts a time: the checks are that it runs,
// that the JSON parses and names every benchmark of issue 5 with its counters, that
// the counted work is what each scheme must do, and that the ratios are the
// documented arithmetic on the reported times.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

#include "methods/integrator_registry.h"

namespace {

using nlohmann::json;

class BenchSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::random_device rd;
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("quadmr_bench_smoke_" + std::to_string(rd())));
    std::filesystem::create_directories(*dir_);
    const std::string out = (*dir_ / "bench.json").string();
    const std::string cmd = std::string(QUADMR_BENCH) +
                            " --benchmark_min_time=0.001 --quadmr_calibration_s=0.01"
                            " --benchmark_out_format=json --benchmark_out=" + out +
                            " > " + (*dir_ / "stdout.txt").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(out);
    if (in) {
      try {
        doc_ = new json(json::parse(in));
      } catch (const json::exception&) {
        doc_ = nullptr;
      }
    }
    if (doc_ != nullptr && doc_->contains("benchmarks"))
      for (const auto& b : (*doc_)["benchmarks"]) (*by_name_)[b.at("name").get<std::string>()] = b;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(*dir_, ec);
    delete dir_;
    delete doc_;
  }

  static const json* Find(const std::string& name) {
    auto it = by_name_->find(name);
    return it == by_name_->end() ? nullptr : &it->second;
  }
  static double Counter(const std::string& name, const std::string& counter) {
    const json* b = Find(name);
    if (b == nullptr || !b->contains(counter)) return std::nan("");
    return b->at(counter).get<double>();
  }
  static bool Has(const std::string& integrator) {
    const auto names = quadmr::IntegratorNames();
    return std::find(names.begin(), names.end(), integrator) != names.end();
  }
  // Every benchmark issue 5 names (the SUNDIALS wrapper rows when the registry has them).
  static std::vector<std::string> ExpectedNames() {
    std::vector<std::string> names = {"BM_Rhs/full", "BM_Jacobian"};
    for (const char* p : {"attitude", "none", "paper", "rates"}) {
      names.push_back(std::string("BM_Rhs/slow/") + p);
      names.push_back(std::string("BM_Rhs/fast/") + p);
    }
    // SPEC 1.5: the groups through the model's held-slow evaluator where it offers one.
    for (const char* p : {"paper", "rates"}) {
      names.push_back(std::string("BM_RhsHeld/slow/") + p);
      names.push_back(std::string("BM_RhsHeld/fast/") + p);
      names.push_back(std::string("BM_RhsHold/") + p);
    }
    // The rotor model (SPEC 1.6): its full RHS and its groups, plain and held.
    names.push_back("BM_RotorsRhs/full");
    for (const char* p : {"rotors", "rotors+rates"})
      for (const char* g : {"slow/", "fast/"})
        for (const char* row : {"BM_RotorsRhs/", "BM_RotorsRhsHeld/"})
          names.push_back(std::string(row) + g + p);
    // Issue 32's exponential fast step, structured beside the dense reference.
    for (const char* path : {"structured", "structured_fixed", "dense_reference", "explicit_tau20ms"})
      names.push_back(std::string("BM_RotorsExpStep/") + path);
    // The fixed-size path of the rotor model beside the dynamic one (issue 32 item 10).
    for (const char* c : {"mr-euler-forward_H0.02_m2_exponential", "rk4_h0.001", "esdirk_1e-4",
                          "mri-adaptive_dirk_1e-4"})
      for (const char* path : {"/fixed", "/dynamic"})
        names.push_back(std::string("BM_RotorsPath/") + c + path);
    // Every hand-written integrator of the registry is stepped (selected by traits), and
    // each single-rate one other than rk4 also runs at the baseline's step.
    for (const auto& info : quadmr::IntegratorCatalog()) {
      if (!info.traits.hand_written || !info.traits.fixed_step) continue;
      names.push_back("BM_Step/" + info.name);
      if (!info.traits.multirate && info.name != "rk4")
        names.push_back("BM_Run/" + info.name + "_h0.001");
    }
    for (const auto& [name, H, m] : RunCases()) names.push_back("BM_Run/" + name);
    names.insert(names.end(), {"BM_Peer/odeint_rk4_h0.001", "BM_Peer/odeint_dopri5_1e-8"});
    // The swarm at N = 1000 (scale_bench.cc, study scale's companion).
    names.insert(names.end(), {"BM_Swarm/rhs/1000", "BM_Swarm/rhs_vehicle_per_call/1000",
                               "BM_Swarm/rhs_independent/1000", "BM_Swarm/rhs_soa/1000",
                               "BM_Swarm/rk4/1000",
                               "BM_Swarm/mr-euler-forward/1000", "BM_Swarm/cvode_klu/1000",
                               "BM_Swarm/cvode_gmres/1000"});
    for (const char* c :
         {"arkode-erk_rk4_h0.001", "arkode-mri_MIS_KW3_H0.004_m4", "cvode_1e-8"}) {
      names.push_back(std::string("BM_RawSundials/") + c);
      const std::string integrator = std::string(c).substr(0, std::string(c).find('_'));
      if (Has(integrator)) {
        names.push_back(std::string("BM_Run/") + c);
        names.push_back("BM_Step/" + integrator);
      }
    }
    return names;
  }
  struct MultirateCase {
    std::string name;
    double H;
    int m;
  };
  // rk4 and the multirate Euler cases: name, macro step, factor (rk4: m = 0).
  static std::vector<MultirateCase> RunCases() {
    std::vector<MultirateCase> v = {{"rk4_h0.001", 0.001, 0},
                                    {"mr-euler-forward_H0.004_m4", 0.004, 4}};
    const std::vector<std::pair<std::string, std::vector<std::string>>> table2 = {
        {"mr-euler-interp", {"0.04", "0.02"}},
        {"mr-euler-forward", {"0.1", "0.05"}},
        {"mr-euler-backward", {"0.04", "0.02"}}};
    for (const auto& [strategy, steps] : table2)
      for (const auto& H : steps)
        for (int m : {2, 4})
          v.push_back({strategy + "_H" + H + "_m" + std::to_string(m), std::stod(H), m});
    return v;
  }

  static std::filesystem::path* dir_;
  static json* doc_;
  static std::map<std::string, json>* by_name_;
  static int exit_code_;
};

std::filesystem::path* BenchSuite::dir_ = nullptr;
json* BenchSuite::doc_ = nullptr;
std::map<std::string, json>* BenchSuite::by_name_ = new std::map<std::string, json>;
int BenchSuite::exit_code_ = -1;

TEST_F(BenchSuite, RunsAndWritesGoogleBenchmarkJson) {
  EXPECT_EQ(exit_code_, 0);
  ASSERT_NE(doc_, nullptr) << "bench.json missing or not JSON";
  EXPECT_TRUE(doc_->contains("context"));
  EXPECT_TRUE(doc_->contains("benchmarks"));
}

// No object of bench.json holds a key twice (the report refuses such a file as damaged:
// the build's "date" once collided with Google Benchmark's own in "context").
TEST_F(BenchSuite, NoObjectHoldsAKeyTwice) {
  std::ifstream in(*dir_ / "bench.json");
  ASSERT_TRUE(in);
  std::vector<std::set<std::string>> open_objects;
  std::vector<std::string> duplicates;
  json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) open_objects.emplace_back();
    if (event == json::parse_event_t::object_end && !open_objects.empty()) open_objects.pop_back();
    if (event == json::parse_event_t::key && !open_objects.empty() &&
        !open_objects.back().insert(parsed.get<std::string>()).second)
      duplicates.push_back(parsed.get<std::string>());
    return true;
  };
  const json parsed = json::parse(in, check);
  EXPECT_TRUE(parsed.contains("context"));
  EXPECT_TRUE(duplicates.empty()) << "duplicate key: " << duplicates.front();
}

TEST_F(BenchSuite, ContextNamesTheBuildTheMachineAndTheCalibration) {
  ASSERT_NE(doc_, nullptr);
  const json& c = (*doc_)["context"];
  for (const char* key : {"git_hash", "compiler", "cxx_flags", "build_type", "sundials_version",
                          "cpu", "rhs_full_ns_calibrated", "rhs_fast_ns_calibrated.paper",
                          "rhs_slow_ns_calibrated.paper", "overhead_ratio_definition"}) {
    ASSERT_TRUE(c.contains(key)) << key;
    EXPECT_FALSE(c[key].get<std::string>().empty()) << key;
  }
  EXPECT_EQ(c["sundials_version"].get<std::string>().substr(0, 2), "6.");
  EXPECT_GT(std::stod(c["rhs_full_ns_calibrated"].get<std::string>()), 0.0);
}

TEST_F(BenchSuite, ListsEveryNamedBenchmarkWithoutErrors) {
  ASSERT_NE(doc_, nullptr);
  for (const auto& name : ExpectedNames()) {
    const json* b = Find(name);
    ASSERT_NE(b, nullptr) << name << " missing";
    EXPECT_FALSE(b->value("error_occurred", false)) << name << ": " << b->value("error_message", "");
  }
}

TEST_F(BenchSuite, EveryRunCarriesItsWorkAndOverheadCounters) {
  ASSERT_NE(doc_, nullptr);
  int runs = 0;
  for (const auto& [name, b] : *by_name_) {
    if (name.rfind("BM_Run/", 0) != 0 && name.rfind("BM_Peer/", 0) != 0 &&
        name.rfind("BM_RawSundials/", 0) != 0)
      continue;
    ++runs;
    for (const char* counter : {"rhs_evals", "time_per_rhs", "overhead_ratio", "split_ratio", "steps"}) {
      ASSERT_TRUE(b.contains(counter)) << name << " has no " << counter;
      const double v = b[counter].get<double>();
      EXPECT_TRUE(std::isfinite(v) && v > 0) << name << "." << counter << " = " << v;
    }
  }
  EXPECT_GE(runs, 19);
  EXPECT_GT(Counter("BM_Peer/odeint_dopri5_1e-8", "global_error"), 0.0);
  EXPECT_GT(Counter("BM_Run/rk4_h0.001", "global_error"), 0.0);
}

TEST_F(BenchSuite, CountsTheRhsWorkEachSchemeMustDo) {
  ASSERT_NE(doc_, nullptr);
  // `paper` partition: 4 fast states (vx, vy, q, r), 8 slow.  A multirate Euler macro
  // step evaluates the 8 slow components once and the 4 fast ones m times; RK4 four
  // full RHS per step.
  for (const auto& [name, H, m] : RunCases()) {
    const double steps = std::round(5.0 / H);
    const double evals = m == 0 ? 4 * steps : steps * (8.0 + 4.0 * m) / 12.0;
    EXPECT_NEAR(Counter("BM_Run/" + name, "rhs_evals"), evals, 1e-9 * evals) << name;
    EXPECT_EQ(Counter("BM_Run/" + name, "steps"), steps) << name;
  }
  EXPECT_EQ(Counter("BM_Peer/odeint_rk4_h0.001", "rhs_evals"), 20000.0);
  // The exponential step: the rotor block J_FF = -I / tau_m is constant, so the
  // structured path evaluates it once per run, the dense reference once per macro step
  // (250 in 5 s); phi1 of it once on the structured path, every macro step on the
  // dense reference.
  EXPECT_EQ(Counter("BM_RotorsExpStep/structured", "jacobian_evals"), 1.0);
  EXPECT_EQ(Counter("BM_RotorsExpStep/dense_reference", "jacobian_evals"), 250.0);
  EXPECT_GT(Counter("BM_RotorsExpStep/structured", "rhs_per_macro_step_interleaved"), 0.0);
  EXPECT_EQ(Counter("BM_RotorsExpStep/structured", "phi1_evals"), 1.0);
  EXPECT_EQ(Counter("BM_RotorsExpStep/dense_reference", "phi1_evals"), 250.0);
  EXPECT_EQ(Counter("BM_RotorsExpStep/structured_fixed", "jacobian_evals"), 1.0);
  EXPECT_EQ(Counter("BM_RotorsExpStep/structured_fixed", "phi1_evals"), 1.0);
  // The fixed-size path does the same work as the dynamic one (bit for bit the same run).
  for (const char* c : {"mr-euler-forward_H0.02_m2_exponential", "rk4_h0.001", "esdirk_1e-4",
                        "mri-adaptive_dirk_1e-4"}) {
    const std::string row = std::string("BM_RotorsPath/") + c;
    EXPECT_GT(Counter(row + "/fixed", "rhs_evals"), 0.0) << c;
    EXPECT_EQ(Counter(row + "/fixed", "rhs_evals"), Counter(row + "/dynamic", "rhs_evals")) << c;
    EXPECT_EQ(Counter(row + "/fixed", "steps"), Counter(row + "/dynamic", "steps")) << c;
    EXPECT_GT(Counter(row + "/fixed", "fixed_over_dynamic_interleaved"), 0.0) << c;
  }
  // ERKStep with the RK4 table: four evaluations per step, and ARKODE's one at t0.
  EXPECT_EQ(Counter("BM_RawSundials/arkode-erk_rk4_h0.001", "rhs_evals"), 20001.0);
  // Without the wrapper, SUNDIALS does the same work as with it.
  for (const char* c : {"arkode-erk_rk4_h0.001", "arkode-mri_MIS_KW3_H0.004_m4", "cvode_1e-8"}) {
    const std::string wrapped = std::string("BM_Run/") + c;
    if (Find(wrapped) == nullptr) continue;
    const std::string raw = std::string("BM_RawSundials/") + c;
    for (const char* counter : {"rhs_evals", "steps", "jacobian_evals"})
      EXPECT_EQ(Counter(wrapped, counter), Counter(raw, counter)) << c << " " << counter;
    // ... and reaches the same state: the same method on the same RHS.
    const double e = Counter(wrapped, "final_error");
    EXPECT_NEAR(Counter(raw, "final_error"), e, 1e-9 * e + 1e-15) << c;
  }
}

TEST_F(BenchSuite, RatiosAreTheDocumentedArithmeticOnTheReportedTime) {
  ASSERT_NE(doc_, nullptr);
  const double full_ns =
      std::stod((*doc_)["context"]["rhs_full_ns_calibrated"].get<std::string>());
  for (const char* name : {"BM_Run/rk4_h0.001", "BM_Peer/odeint_rk4_h0.001"}) {
    const json* b = Find(name);
    ASSERT_NE(b, nullptr) << name;
    ASSERT_EQ(b->at("time_unit").get<std::string>(), "ns");
    const double t = b->at("cpu_time").get<double>();
    const double evals = b->at("rhs_evals").get<double>();
    // The context rounds the calibrated time to 1e-3 ns.
    EXPECT_NEAR(b->at("overhead_ratio").get<double>(), t / (evals * full_ns), 1e-3 * t / (evals * full_ns))
        << name;
    // Seconds per evaluation (cpu_time is in ns).
    EXPECT_NEAR(b->at("time_per_rhs").get<double>(), 1e-9 * t / evals, 1e-18 * t / evals) << name;
  }
  // The split components really are fewer: BM_Rhs/fast/paper evaluates 4 of 12.
  EXPECT_EQ(Counter("BM_Rhs/fast/paper", "components"), 4.0);
  EXPECT_EQ(Counter("BM_Rhs/slow/paper", "components"), 8.0);
  EXPECT_EQ(Counter("BM_Rhs/fast/none", "components"), 0.0);
  EXPECT_EQ(Counter("BM_RhsHeld/fast/paper", "components"), 4.0);
  // `attitude` holds nothing that depends on slow states only: no evaluator, no row.
  EXPECT_EQ(Find("BM_RhsHeld/fast/attitude"), nullptr);
  EXPECT_EQ(Counter("BM_RotorsRhsHeld/fast/rotors", "components"), 4.0);
  EXPECT_EQ(Counter("BM_RotorsRhs/full", "components"), 16.0);
}

// The fleet entries (fleet_bench.cc, issue 34): each ran, rk4 steps every vehicle 0.04 /
// 0.02 = 2 times, mr-fleet's class shares add up to 1, its overhead over the batched rk4
// kernel per vehicle RHS is a finite positive ratio; with one class (erk-global) all in
// class 0.
TEST_F(BenchSuite, FleetEntriesCarryTheirCounters) {
  ASSERT_NE(doc_, nullptr);
  for (const char* active : {"0.01", "0.1", "1"}) {
    for (const char* method : {"mr-fleet", "erk-global", "rk4"}) {
      const std::string name = std::string("BM_Fleet/") + method + "/" + active + "/10000";
      const json* b = Find(name);
      ASSERT_NE(b, nullptr) << name << " missing";
      EXPECT_FALSE(b->value("error_occurred", false)) << name << ": " << b->value("error_message", "");
      EXPECT_GT(Counter(name, "time_per_vehicle_step"), 0.0) << name;
      EXPECT_GT(Counter(name, "time_per_vehicle_rhs"), 0.0) << name;
    }
    const std::string rk4 = std::string("BM_Fleet/rk4/") + active + "/10000";
    EXPECT_EQ(Counter(rk4, "vehicle_steps_per_vehicle"), 2.0);
    const std::string fleet = std::string("BM_Fleet/mr-fleet/") + active + "/10000";
    double share = 0;
    for (int k = 0; k < 4; ++k) share += Counter(fleet, ("class_" + std::to_string(k)).c_str());
    EXPECT_NEAR(share, 1.0, 1e-12) << fleet;
    const double over = Counter(fleet, "over_rk4_per_rhs");
    EXPECT_TRUE(std::isfinite(over) && over > 0) << fleet;
    EXPECT_EQ(Counter(std::string("BM_Fleet/erk-global/") + active + "/10000", "class_0"), 1.0);
  }
}

// The console (stdout) prints every counter in its unit (issue 23): a ratio or an error
// as a plain number, a time with its unit, a count in full.
TEST_F(BenchSuite, ConsolePrintsEveryCounterInItsUnit) {
  std::ifstream in(*dir_ / "stdout.txt");
  ASSERT_TRUE(in);
  std::stringstream text;
  text << in.rdbuf();
  const std::string out = text.str();
  const auto value_of = [&](const std::string& row, const std::string& counter) {
    const std::regex re("\\n" + std::regex_replace(row, std::regex("[.+]"), "\\$&") +
                        " [^\\n]* " + counter + "=([^ \\n]*)");
    std::smatch m;
    return std::regex_search(out, m, re) ? m[1].str() : std::string("<missing>");
  };
  const std::regex plain("-?[0-9]+(\\.[0-9]+)?(e[-+][0-9]+)?");
  const std::regex time("[0-9]+(\\.[0-9]+)?(ns|us|ms|s)");
  for (const char* c : {"overhead_ratio", "split_ratio", "final_error", "global_error"})
    EXPECT_TRUE(std::regex_match(value_of("BM_Run/rk4_h0.001", c), plain))
        << c << "=" << value_of("BM_Run/rk4_h0.001", c);
  EXPECT_EQ(value_of("BM_Run/rk4_h0.001", "rhs_evals"), "20000");
  EXPECT_TRUE(std::regex_match(value_of("BM_Run/rk4_h0.001", "time_per_rhs"), time))
      << value_of("BM_Run/rk4_h0.001", "time_per_rhs");
  EXPECT_TRUE(std::regex_match(value_of("BM_Rhs/fast/paper", "cost_fraction"), plain))
      << value_of("BM_Rhs/fast/paper", "cost_fraction");
  EXPECT_TRUE(std::regex_match(value_of("BM_Step/rk4", "time_per_step"), time))
      << value_of("BM_Step/rk4", "time_per_step");
}

}  // namespace
