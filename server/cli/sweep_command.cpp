// `hexapod sweep`: the study's (Kp, Ki) gain sweep on the single-limb rig (SPEC §8.1).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "server/cli/command.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/picture.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/ranges.hpp"
#include "server/jobs/limb_jobs.hpp"
#include "server/jobs/remote.hpp"
#include "sim/experiments/limb_experiments.hpp"

namespace hexapod::cli {
namespace {

struct SweepOptions {
  std::string kp = "0.1:10.2:0.1";
  std::string ki = "0.1:10.2:0.1";
  double kd = 0.1;
  double seconds = 6.0;
  double target_deg = 45.0;
  int workers = 0;
  std::string out;
  std::string picture;
};

int RunSweep(const SweepOptions& o) {
  GainSweepSpec spec;
  std::unique_ptr<PendingFile> csv;
  try {
    spec.kp = ParseGridAxis(o.kp, "--kp");
    spec.ki = ParseGridAxis(o.ki, "--ki");
    spec.run.gains = {0.0, 0.0, o.kd, {}, {}};
    spec.run.seconds = o.seconds;
    spec.run.target_deg = o.target_deg;
    jobs::ValidateSweepSpec(spec, "--kp", "--ki");
    csv = std::make_unique<PendingFile>(o.out);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod sweep: %s\n", e.what());
    return kExitBadInput;
  }

  const std::size_t pairs = spec.kp.Values().size() * spec.ki.Values().size();
  // Under mpirun/srun the pairs go to the worker ranks (docs/cluster.md).
  jobs::RemoteBackend* const remote = jobs::ActiveRemoteBackend();
  const bool on_mpi = remote != nullptr && remote->Workers() > 0;
  const int workers = on_mpi ? remote->Workers() : ResolveWorkers(o.workers);
  const std::string where = on_mpi
                                ? remote->Describe()
                                : std::to_string(workers) + (workers == 1 ? " worker" : " workers");
  std::fprintf(stderr, "sweeping %zu (Kp, Ki) pairs, %g s each, on %s\n", pairs, o.seconds,
               where.c_str());
  ProgressBar bar("sweep", static_cast<double>(pairs), "pairs");
  const auto t0 = std::chrono::steady_clock::now();
  const auto evaluator = jobs::MakeEvaluator(remote, workers, jobs::kGainSweepItems,
                                             [&] { return jobs::GainSweepContext(spec); });
  const auto rows = RunGainSweep(spec, *evaluator, [&](std::size_t done, std::size_t) {
    bar.Update(static_cast<double>(done));
  });
  bar.Finish();
  if (rows.empty()) {
    std::fprintf(
        stderr, "hexapod sweep: %s\n",
        remote != nullptr && remote->Stopped() ? remote->StopReason().c_str() : "cancelled");
    return kExitFailure;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  csv->stream() << jobs::SweepCsv(rows);
  csv->Commit();
  const GainSweepRow* best = &jobs::BestSweepRow(rows);
  const auto diverged =
      std::count_if(rows.begin(), rows.end(), [](const auto& r) { return r.diverged; });
  std::printf("%zu pairs in %.1f s (%.0f pairs/s, %s) -> %s\n", rows.size(), wall,
              static_cast<double>(rows.size()) / wall, where.c_str(), o.out.c_str());
  std::printf("lowest sum of e^2: %.4g rad^2 at Kp %g, Ki %g", best->sum_sq_error, best->kp,
              best->ki);
  if (best->time_to_target_s)
    std::printf(" (reaches %g deg at %.3f s)", o.target_deg, *best->time_to_target_s);
  std::printf("\n%ld pairs diverged\n", static_cast<long>(diverged));
  return WriteOptionalPicture("sweep", o.picture,
                              [&] { jobs::DrawSweepHeatMap(o.picture, spec, rows); });
}

}  // namespace

Command AddSweepCommand(CLI::App& root) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* app = root.add_subcommand(
      "sweep", "Sweep (Kp, Ki) on the single lifted limb and record the squared error");
  app->add_option("--kp", o->kp, "Kp grid START:STOP:STEP (N m/rad)")->capture_default_str();
  app->add_option("--ki", o->ki, "Ki grid START:STOP:STEP (N m/(rad s))")->capture_default_str();
  app->add_option("--kd", o->kd, "Kd for every pair (N m s/rad)")->capture_default_str();
  app->add_option("--seconds", o->seconds, "Simulated time per pair")->capture_default_str();
  app->add_option("--target-deg", o->target_deg, "Target angle, lifted outward from hanging")
      ->capture_default_str();
  app->add_option("--workers", o->workers, "Worker threads (0: one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  app->add_option("--out", o->out, "CSV: kp, ki, kd, sum_sq_error, time_to_target_s")->required();
  app->add_option("--picture", o->picture, "PNG heat map of the error surface");
  return {app, [o] { return RunSweep(*o); }};
}

}  // namespace hexapod::cli
