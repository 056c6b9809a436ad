// `hexapod evolve`: optimisers on a known function (SPEC §7.3). Evolving walking controllers
// (`--task stand|walk`) is the next step of the evolution issue and is refused for now.

#include <cmath>
#include <cstdio>
#include <memory>

#include "server/cli/command.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/picture.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/ranges.hpp"
#include "server/cli/run_record.hpp"
#include "server/plot/plot.hpp"
#include "sim/experiments/function_optimization.hpp"

namespace hexapod::cli {
namespace {

struct EvolveOptions {
  std::string problem;
  std::string task;
  int dims = 2;
  double a = 2.0;
  std::string optimizer = "study-ga";
  int generations = 3000;
  std::string seeds = "1-20";
  std::int64_t max_evaluations = 0;
  std::uint64_t rotation_seed = 0;
  int workers = 0;
  std::string json;
  std::string picture;
};

// "1-20" or "1,4,7".
std::vector<std::uint64_t> ParseSeeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  const auto dash = text.find('-');
  if (dash != std::string::npos && text.find(',') == std::string::npos) {
    const double lo = ParseNumber(text.substr(0, dash), "--seeds");
    const double hi = ParseNumber(text.substr(dash + 1), "--seeds");
    if (lo < 0 || hi < lo || hi - lo > 100000 || lo != std::floor(lo) || hi != std::floor(hi)) {
      throw std::invalid_argument("--seeds: expected FIRST-LAST with 0 <= FIRST <= LAST, got '" +
                                  text + "'");
    }
    for (auto s = static_cast<std::uint64_t>(lo); s <= static_cast<std::uint64_t>(hi); ++s) {
      seeds.push_back(s);
    }
    return seeds;
  }
  for (double v : ParseNumberList(text, "--seeds")) {
    if (v < 0 || v != std::floor(v)) throw std::invalid_argument("--seeds: not a seed: " + text);
    seeds.push_back(static_cast<std::uint64_t>(v));
  }
  return seeds;
}

void Draw(const std::string& path, const FunctionStudySpec& spec, const FunctionStudy& study) {
  plot::Panel panel{
      "best value so far, one line per seed", "generation", "f (log scale)", {}, true};
  for (const auto& r : study.runs) {
    plot::Series s{"seed " + std::to_string(r.seed), {}, {}};
    for (std::size_t g = 0; g < r.best_per_generation.size(); ++g) {
      s.x.push_back(static_cast<double>(g + 1));
      s.y.push_back(std::max(r.best_per_generation[g], 1e-12));  // log axis: floor at 1e-12
    }
    panel.series.push_back(std::move(s));
  }
  char title[160];
  std::snprintf(title, sizeof title,
                "%s on Rastrigin (n = %d, A = %g): median %.3g, %.0f %% below %g",
                spec.optimizer.c_str(), spec.dims, spec.a, study.median,
                100.0 * study.success_fraction, spec.success_below);
  plot::WriteLinePlots(path, title, {panel}, 1000, 600);
}

int RunEvolve(const EvolveOptions& o) {
  FunctionStudySpec spec;
  std::unique_ptr<PendingFile> json;
  try {
    if (!o.task.empty()) {
      throw std::invalid_argument("--task " + o.task +
                                  ": evolving walking controllers is not implemented yet; "
                                  "use --problem rastrigin");
    }
    if (o.problem != "rastrigin") throw std::invalid_argument("--problem: expected rastrigin");
    spec.dims = o.dims;
    spec.a = o.a;
    spec.optimizer = o.optimizer;
    spec.generations = o.generations;
    spec.seeds = ParseSeeds(o.seeds);
    spec.max_evaluations = o.max_evaluations;
    spec.rotation_seed = o.rotation_seed;
    spec.Validate();
    if (!o.json.empty()) json = std::make_unique<PendingFile>(o.json);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod evolve: %s\n", e.what());
    return kExitBadInput;
  }
  ProgressBar bar("evolve", static_cast<double>(spec.seeds.size()), "seeds");
  const FunctionStudy study = RunRastriginStudy(
      spec, o.workers,
      [&](std::size_t done, std::size_t) { bar.Update(static_cast<double>(done)); });
  bar.Finish();

  nlohmann::json doc = {{"run", RunRecord("evolve", {{"problem", "rastrigin"},
                                                     {"dims", spec.dims},
                                                     {"A", spec.a},
                                                     {"optimizer", spec.optimizer},
                                                     {"generations", spec.generations},
                                                     {"seeds", spec.seeds},
                                                     {"max_evaluations", spec.max_evaluations},
                                                     {"rotation_seed", spec.rotation_seed}})},
                        {"summary",
                         {{"median", study.median},
                          {"q1", study.q1},
                          {"q3", study.q3},
                          {"fraction_below", study.success_fraction},
                          {"threshold", spec.success_below}}},
                        {"runs", nlohmann::json::array()}};
  std::printf("%6s %14s %12s %14s  %s\n", "seed", "best f", "evaluations", "evals to 1e-3",
              "location");
  for (const auto& r : study.runs) {
    std::vector<double> x(r.best_x.data(), r.best_x.data() + r.best_x.size());
    doc["runs"].push_back({{"seed", r.seed},
                           {"best", r.best},
                           {"location", x},
                           {"evaluations", r.evaluations},
                           {"evaluations_to_success",
                            r.evaluations_to_success ? nlohmann::json(*r.evaluations_to_success)
                                                     : nlohmann::json(nullptr)}});
    std::printf("%6llu %14.6g %12lld %14s  (%s)\n", static_cast<unsigned long long>(r.seed), r.best,
                static_cast<long long>(r.evaluations),
                r.evaluations_to_success ? std::to_string(*r.evaluations_to_success).c_str() : "-",
                x.size() <= 4 ? [&] {
                  std::string s;
                  for (double v : x) s += (s.empty() ? "" : ", ") + std::to_string(v).substr(0, 8);
                  return s;
                }().c_str()
                              : "...");
  }
  std::printf("median %.4g (quartiles %.4g, %.4g); %.0f %% of seeds below %g\n", study.median,
              study.q1, study.q3, 100.0 * study.success_fraction, spec.success_below);
  if (json) {
    json->stream() << doc.dump(2) << '\n';
    json->Commit();
  }
  return WriteOptionalPicture("evolve", o.picture, [&] { Draw(o.picture, spec, study); });
}

}  // namespace

Command AddEvolveCommand(CLI::App& root) {
  auto o = std::make_shared<EvolveOptions>();
  CLI::App* app = root.add_subcommand(
      "evolve", "Optimisers (study GA, CMA-ES, differential evolution) on Rastrigin");
  app->add_option("--problem", o->problem, "Known test function: rastrigin");
  app->add_option("--task", o->task, "stand|walk (not implemented yet)");
  app->add_option("--dims", o->dims, "Dimensions n")->capture_default_str();
  app->add_option("--A", o->a, "Rastrigin's A")->capture_default_str();
  app->add_option("--optimizer", o->optimizer, "study-ga, cmaes or de")
      ->capture_default_str()
      ->check(CLI::IsMember({"study-ga", "cmaes", "de"}));
  app->add_option("--generations", o->generations, "Generations per run")->capture_default_str();
  app->add_option("--seeds", o->seeds, "FIRST-LAST or a list")->capture_default_str();
  app->add_option("--max-evaluations", o->max_evaluations,
                  "Stop each run after the generation that reaches this many (0: no cap)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--rotation-seed", o->rotation_seed,
                  "Rotate Rastrigin by a random rotation with this seed (0: not rotated)")
      ->capture_default_str();
  app->add_option("--workers", o->workers, "Threads (0: one per core)")->capture_default_str();
  app->add_option("--json", o->json, "Per-seed results and summary");
  app->add_option("--picture", o->picture, "PNG: best value per generation");
  return {app, [o] { return RunEvolve(*o); }};
}

}  // namespace hexapod::cli
