#include <chrono>
#include <fmt/format.h>
#include <iostream>

#include "studies/study.h"
#include "studies/studies.h"

namespace quadmr {

const std::vector<StudyInfo>& StudyCatalog() {
  // Run order of `study all`: eigen first, since it writes eigen/suggested.json, the
  // `suggested` partition that later studies read from the results folder.
  static const std::vector<StudyInfo> studies = {
      {"eigen", "closed-loop Jacobian eigenvalues, participation factors, partitions (Fig. 2)",
       RunEigenStudy},
      {"table2", "largest H with e_pos < 10 % per strategy, then the four cases (Table 2)",
       RunTable2Study},
      {"worst-variable", "MAE per state of the best configuration; worst state (Fig. 3)",
       RunWorstVariableStudy},
      {"speedup", "RK4 h = 0.001 against mr-euler-forward h = 0.001, m = 4 (Fig. 4)",
       RunSpeedupStudy},
      {"work-precision", "every integrator over a sweep: error against cost, Pareto front",
       RunWorkPrecisionStudy},
      {"stability", "spectral radius of the one-macro-step amplification matrix; hmax",
       RunStabilityStudy},
      {"control", "delayed 15 Hz pose, 40 Hz outer loop, multirate prediction (section 6)",
       RunControlStudy},
  };
  return studies;
}

std::vector<std::string> StudyNames() {
  std::vector<std::string> names;
  for (const auto& s : StudyCatalog()) names.push_back(s.name);
  return names;
}

bool RunStudy(const StudyInfo& study, const Registry& registry, const Config& config,
              const std::filesystem::path& results_dir, bool quick, Progress& progress) {
  const auto dir = results_dir / study.name;
  std::filesystem::create_directories(dir);
  StudyContext ctx{registry, config, dir, results_dir, quick, progress};
  const auto start = std::chrono::steady_clock::now();
  progress.Stage(study.name, quick ? "start (--quick)" : "start");
  nlohmann::json meta;
  meta["study"] = study.name;
  meta["quick"] = quick;
  meta["configuration"] = ConfigToJson(config);
  meta["build"] = BuildAndMachineInfo();
  bool ok = true;
  try {
    study.run(ctx);
    meta["status"] = "ok";
  } catch (const std::exception& e) {
    ok = false;
    meta["status"] = "failed";
    meta["error"] = e.what();
    std::cerr << "quadmr study " << study.name << ": " << e.what() << "\n";
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  meta["wall_time_s"] = seconds;
  meta["settings"] = ctx.meta;
  std::ofstream(dir / "meta.json") << meta.dump(2) << "\n";
  progress.Done(study.name, seconds);
  return ok;
}

}  // namespace quadmr
