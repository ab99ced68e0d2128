#include "comparison/kpr_orders.h"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <map>
#include <limits>
#include <regex>
#include <sstream>

#include "simulation/config.h"
#include "comparison/run_support.h"
#include "comparison/split.h"

namespace quadmr {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The example's metric over the outputs after t0: sqrt(sum (du^2 + dv^2) / N / 2).
double RmsError(const Problem& problem, const RunResult& run) {
  if (!run.status.ok) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (size_t k = 1; k < run.t.size(); ++k)
    sum += (run.y.row(static_cast<Eigen::Index>(k)).transpose() - *problem.Exact(run.t[k]))
               .squaredNorm();
  return std::sqrt(sum / static_cast<double>(run.t.size() - 1) / 2);
}

// One run's outcome: its RMS error (+inf when it failed) and status.
struct KprPoint {
  double error = 0;
  std::string status;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(KprPoint, error, status)

struct KprLine {
  std::string method;
  int m;
  std::string coupling, inner;  // for arkode-mri
  std::function<IntegratorOptions(double)> options;
};

std::vector<KprLine> Lines(const KprOrderSettings& s) {
  std::vector<KprLine> lines;
  for (const std::string name : {"euler", "rk4"})
    lines.push_back({name, 1, "", "", [name](double h) { return SingleStepOptions(name, h); }});
  for (const auto& strategy : s.mr_strategies) {
    const std::string integrator = StrategyIntegrator("kpr_orders.mr_strategies", strategy);
    lines.push_back({fmt::format("{}/m={}", integrator, s.m), s.m, "", "",
                     [integrator, m = s.m](double H) {
                       return MultirateOptions(integrator, H, m);
                     }});
  }
  for (const auto& [coupling, inner] : s.mri)
    lines.push_back({fmt::format("arkode-mri/{}/{}", coupling, inner), s.m, coupling, inner,
                     [coupling, inner, m = s.m](double H) {
                       IntegratorOptions o = MultirateOptions("arkode-mri", H, m);
                       o.coupling = coupling;
                       o.inner_table = inner;
                       return o;
                     }});
  return lines;
}

// The published run with this line's settings at slow step H, if any.
const PublishedKpr* Match(const std::vector<PublishedKpr>& published, const KprLine& line,
                          double H) {
  for (const auto& p : published)
    if (!line.coupling.empty() && p.coupling == line.coupling && p.inner_table == line.inner &&
        std::abs(p.hs - H) <= 1e-12 * H && std::lround(p.hs / p.hf) == line.m)
      return &p;
  return nullptr;
}

}  // namespace

std::vector<PublishedKpr> ReadPublishedKpr(const std::filesystem::path& dir) {
  // "solver: exp-4/exp-3 (MRI-GARK-ERK45a / ERK-3-3)": the coupling and the inner order.
  static const std::regex kMriGark(
      R"(solver: exp-\d/exp-\d \((MRI-GARK-ERK\w+) / ERK-(\d)-\d\))");
  std::vector<PublishedKpr> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("ark_kpr_mri", 0) != 0 || entry.path().extension() != ".out" ||
        name.find("f2003") != std::string::npos)
      continue;
    std::ifstream in(entry.path());
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string text = buffer.str();
    auto number = [&](const std::string& key) {
      std::smatch m;
      const std::regex pattern("\\b" + key + " = ([-+0-9.eE]+)");
      return std::regex_search(text, m, pattern) ? std::stod(m[1]) : kNan;
    };
    PublishedKpr p{name, "", "", number("hs"), number("hf"), number("G"),
                   number("w"), number("e"), number("total error")};
    std::smatch m;
    if (text.find("exp-3/exp-3 (standard MIS)") != std::string::npos) {
      p.coupling = "MIS_KW3", p.inner_table = "rk3";
    } else if (std::regex_search(text, m, kMriGark)) {
      p.coupling = std::regex_replace(m[1].str(), std::regex("-"), "_");
      p.inner_table = "rk" + m[2].str();
    } else {
      continue;  // no slow or no fast part, or an implicit slow method
    }
    if (std::isfinite(p.hs) && std::isfinite(p.hf) && std::isfinite(p.total_error))
      out.push_back(std::move(p));
  }
  return out;
}

std::vector<KprOrderRow> KprOrders(const Registry& registry, const KprOrderSettings& settings) {
  const Config config = ParseConfig(registry, LoadConfigTable(std::nullopt, {"model=kpr"}));
  const auto problem = BuildProblem(registry, config);
  const Partition split = ResolvePartition(registry, config);
  // SUNDIALS' runs match only at the example's parameters, which are kpr's defaults.
  std::map<std::string, double> params;
  for (const auto& [key, value] : registry.model("kpr").params) params[key] = value;
  for (const auto& [key, value] : config.params) params[key] = value;
  std::vector<PublishedKpr> published;
  for (auto& p : ReadPublishedKpr(settings.examples_dir))
    if (p.G == params["G"] && p.w == params["omega"] && p.e == params["e"])
      published.push_back(std::move(p));
  // Every (line, h) is one run, split over the MPI ranks (SPEC 6.4); the observed
  // orders, which pair neighbouring points, are taken afterwards in line order.  Run j
  // is h[j / lines] of line j % lines: neighbouring runs are other lines at the same
  // h, so that round robin does not hand the smallest (costliest) h of every line to
  // the same rank.
  const std::vector<KprLine> lines = Lines(settings);
  const size_t nh = settings.h.size(), nl = lines.size();
  const auto points = parallel::SplitRuns<KprPoint>(
      static_cast<std::int64_t>(nl * nh),
      [&](std::int64_t j) {
        const KprLine& line = lines[static_cast<size_t>(j) % nl];
        const RunResult run = problem->Simulate(line.options(settings.h[static_cast<size_t>(j) / nl]),
                                                split, problem->output_dt());
        return KprPoint{RmsError(*problem, run),
                        run.status.ok ? "ok" : run.status.Describe(problem->state_names())};
      },
      ToCbor<KprPoint>, FromCbor<KprPoint>, parallel::SplitOptions{"kpr-orders", 1, nullptr});
  std::vector<KprOrderRow> rows;
  for (size_t i = 0; i < lines.size(); ++i) {
    const KprLine& line = lines[i];
    double prev_h = kNan, prev_e = kNan;
    for (size_t k = 0; k < nh; ++k) {
      const double h = settings.h[k];
      const KprPoint& point = points[k * nl + i];
      KprOrderRow r{line.method, h, line.m, point.error, kNan, point.status, {}, ""};
      if (std::isfinite(r.error) && std::isfinite(prev_e) && r.error > 0 && prev_e > 0)
        r.observed_order = std::log(prev_e / r.error) / std::log(prev_h / h);
      if (const PublishedKpr* p = Match(published, line, h))
        r.published_error = p->total_error, r.published_file = p->file;
      prev_h = h, prev_e = r.error;
      rows.push_back(std::move(r));
    }
  }
  return rows;
}

}  // namespace quadmr
