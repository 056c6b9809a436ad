// `hexapod run SPEC.json --out DIR`: any job spec (docs/jobs.md), offline, through the same
// RunJob() as the server's jobs: the same result and artifacts.

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "api/json_codec.hpp"
#include "api/schema.hpp"
#include "server/cli/command.hpp"
#include "server/cli/progress.hpp"
#include "server/jobs/job_runner.hpp"
#include "server/jobs/remote.hpp"
#include "sim/experiments/parallel.hpp"

namespace hexapod::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct RunOptions {
  std::string spec;
  std::string out;
  int workers = 0;
  bool resume = false;
  bool progress_json = false;
  bool stdin_cancel = false;
};

// Ctrl-C asks the job to stop at its next check; a second Ctrl-C ends the process at once.
CancelToken cancel_requested{false};
static_assert(CancelToken::is_always_lock_free, "set from a signal handler");
void OnRunInterrupt(int) {
  cancel_requested = true;
  std::signal(SIGINT, SIG_DFL);
}

// Offline, a reference is a path relative to the spec file's directory; the server's
// "job:" and "model:" references need the server.
fs::path ResolveOffline(const fs::path& spec_dir, std::string_view ref, std::string_view what) {
  if (ref.starts_with("job:") || ref.starts_with("model:")) {
    throw jobs::JobInputError(std::string(what) + " '" + std::string(ref) +
                              "': server references need the server (POST /api/jobs)");
  }
  const fs::path path(ref);
  return path.is_absolute() ? path : spec_dir / path;
}

std::string Size(const fs::path& path) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (ec) return "?";
  char text[32];
  if (bytes < 10'000) {
    std::snprintf(text, sizeof text, "%llu B", static_cast<unsigned long long>(bytes));
  } else if (bytes < 10'000'000) {
    std::snprintf(text, sizeof text, "%.0f kB", static_cast<double>(bytes) / 1e3);
  } else {
    std::snprintf(text, sizeof text, "%.0f MB", static_cast<double>(bytes) / 1e6);
  }
  return text;
}

// One line on what the job found, from its result document.
void PrintSummary(const std::string& kind, const json& r) {
  const auto num = [&](const json& j) { return j.is_number() ? j.get<double>() : 0.0; };
  if (kind == "simulate") {
    std::printf("walked %.3f m in %.2f s (%.2f m/min), %s\n", num(r["distance_m"]),
                num(r["duration_s"]), num(r["speed_m_per_min"]),
                r["fell"] == true ? "fell" : "did not fall");
    if (r["completed"] == false) {
      std::printf("diverged at t = %.3f s: %s\n", num(r["divergence"]["t_s"]),
                  r["divergence"]["reason"].get<std::string>().c_str());
    }
  } else if (kind == "sweep") {
    std::printf("%d pairs, %d diverged", r["pairs"].get<int>(), r["diverged"].get<int>());
    if (r["best"].is_object()) {
      std::printf("; lowest sum of e^2 %.4g rad^2 at Kp %g, Ki %g", num(r["best"]["sum_sq_error"]),
                  num(r["best"]["kp"]), num(r["best"]["ki"]));
    }
    std::printf("\n");
  } else if (kind == "step_response") {
    std::printf("sum of e^2 %.4f rad^2, overshoot %.3f deg, final angle %.3f deg%s\n",
                num(r["sum_sq_error"]), num(r["overshoot_deg"]), num(r["final_angle_deg"]),
                r["diverged"] == true ? " (DIVERGED)" : "");
  } else if (kind == "terrain_suite") {
    for (const auto& h : r["summary"]) {
      std::printf("height %.3f m: %d/%d passed, median %.2f m/min\n", num(h["height_m"]),
                  h["passed"].get<int>(), h["walks"].get<int>(), num(h["median_speed_m_per_min"]));
    }
  } else if (kind == "record") {
    std::printf("%lld rows%s\n", r["rows"].get<long long>(),
                r["completed"] == true ? "" : " (the walk diverged; rows up to then)");
  } else if (kind == "train") {
    for (const auto& [joint, j] : r["joints"].items()) {
      std::printf("%-10s train_mse %.5f test_mse %.5f\n", joint.c_str(), num(j["train_mse"]),
                  num(j["test_mse"]));
    }
  } else if (kind == "study") {
    for (const auto& s : r["results"]) {
      std::printf("%s %d: test MSE %.5f ± %.5f\n", r["study"] == "clusters" ? "clusters" : "rows",
                  s.contains("clusters") ? s["clusters"].get<int>() : s["train_rows"].get<int>(),
                  num(s["test_mse_mean"]), num(s["test_mse_std"]));
    }
  } else if (kind == "evolve" && r.contains("summary")) {
    std::printf("median best %.4g (quartiles %.4g, %.4g); %.0f %% of seeds below %g\n",
                num(r["summary"]["median"]), num(r["summary"]["q1"]), num(r["summary"]["q3"]),
                100.0 * num(r["summary"]["fraction_below"]), num(r["summary"]["threshold"]));
  }
}

int RunRun(const RunOptions& o) {
  // Read and check everything before the output directory exists.
  json spec;
  const fs::path spec_dir = fs::absolute(fs::path(o.spec)).parent_path();
  const auto resolve = [&](std::string_view ref, std::string_view what) {
    return ResolveOffline(spec_dir, ref, what);
  };
  try {
    std::ifstream in(o.spec, std::ios::binary);
    if (!in) throw std::invalid_argument("cannot read '" + o.spec + "'");
    std::stringstream text;
    text << in.rdbuf();
    spec = api::ParseJson(text.str(), o.spec);
    jobs::ValidateJobSpec(spec, resolve);
  } catch (const api::SchemaError& e) {
    std::fprintf(stderr, "hexapod run: %s does not match the job schema:\n", o.spec.c_str());
    for (const auto& p : e.problems()) {
      std::fprintf(stderr, "  %s: %s\n", p.path.empty() ? "(spec)" : p.path.c_str(),
                   p.message.c_str());
    }
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod run: %s: %s\n", o.spec.c_str(), e.what());
    return kExitBadInput;
  }

  // Under mpirun/srun only the kinds with batch items run: the others would leave the worker
  // ranks idle (docs/cluster.md).
  jobs::RemoteBackend* const remote = jobs::ActiveRemoteBackend();
  if (remote != nullptr && !jobs::HasRemoteItems(spec)) {
    std::fprintf(stderr,
                 "hexapod run: %s: a %s job does not run under MPI (sweep and evolve with a task "
                 "do); start it without mpirun or srun\n",
                 o.spec.c_str(), spec["kind"].get<std::string>().c_str());
    return kExitBadInput;
  }

  const fs::path out(o.out);
  std::error_code ec;
  const bool created = !fs::exists(out, ec);
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    std::fprintf(stderr, "hexapod run: cannot create the output directory '%s'\n", o.out.c_str());
    return kExitBadInput;
  }

  const std::string kind = spec["kind"].get<std::string>();
  jobs::JobContext ctx;
  ctx.out_dir = out;
  ctx.workers = ResolveWorkers(o.workers);
  ctx.resume = o.resume;
  ctx.resolve = resolve;
  ctx.cancel = &cancel_requested;
  ctx.remote = remote;
  ProgressBar bar("run " + kind, 1.0, "");
  ctx.progress = [&](double fraction, std::string_view message) {
    if (o.progress_json) {
      // One JSON line per update, for a parent process (the server's MPI launch) to forward.
      std::printf("%s\n", json{{"progress", fraction}, {"message", message}}.dump().c_str());
      std::fflush(stdout);
      return;
    }
    bar.Update(fraction, std::string(message));
  };
  const bool on_mpi = remote != nullptr && remote->Workers() > 0;
  const std::string where =
      on_mpi ? remote->Describe()
             : std::to_string(ctx.workers) + (ctx.workers == 1 ? " worker" : " workers");
  std::fprintf(stderr, "running the %s job on %s -> %s\n", kind.c_str(), where.c_str(),
               o.out.c_str());

  cancel_requested = false;
  if (o.stdin_cancel) {
    // A parent process (the server's MPI launch) cancels by writing "cancel" on stdin; under
    // mpirun, stdin reaches rank 0 only. The end of stdin is not a cancel: mpirun closes it when
    // it aborts a run, and a worker's failure must be reported as such.
    std::thread([] {
      char buf[256];
      std::string seen;
      for (ssize_t n; (n = ::read(STDIN_FILENO, buf, sizeof buf)) > 0;) {
        seen.append(buf, static_cast<std::size_t>(n));
        if (seen.find("cancel") != std::string::npos) {
          cancel_requested = true;
          return;
        }
        if (seen.size() > 64) seen = seen.substr(seen.size() - 8);  // "cancel" across reads
      }
    }).detach();
  }
  const auto previous = std::signal(SIGINT, OnRunInterrupt);
  struct RestoreSignal {
    decltype(previous) handler;
    ~RestoreSignal() { std::signal(SIGINT, handler); }
  } restore{previous};

  jobs::JobOutcome outcome;
  try {
    outcome = jobs::RunJob(spec, ctx);
  } catch (const jobs::JobCancelled&) {
    bar.Finish();
    if (remote != nullptr && remote->Stopped()) {
      // A failed worker rank (or the launcher's stop): the checkpoint, if the kind has one, is
      // written; --resume continues it, under MPI or not.
      std::fprintf(stderr, "hexapod run: %s; what was written is in %s%s\n",
                   remote->StopReason().c_str(), o.out.c_str(),
                   fs::exists(out / "checkpoint.json") ? " (resume with --resume)" : "");
      return kExitFailure;
    }
    std::fprintf(stderr, "hexapod run: cancelled; what was written is in %s\n", o.out.c_str());
    return kExitFailure;
  } catch (const std::invalid_argument& e) {
    bar.Finish();
    std::fprintf(stderr, "hexapod run: %s: %s\n", o.spec.c_str(), e.what());
    if (created) fs::remove_all(out, ec);  // bad input writes nothing
    return kExitBadInput;
  } catch (const std::exception& e) {
    bar.Finish();
    std::fprintf(stderr, "hexapod run: the %s job failed: %s\n", kind.c_str(), e.what());
    return kExitFailure;
  }
  bar.Finish();

  PrintSummary(kind, outcome.result);
  for (const auto& w : outcome.result["job"]["warnings"]) {
    std::fprintf(stderr, "warning: %s\n", w.get<std::string>().c_str());
  }
  std::printf("%s job in %.1f s -> %s\n", kind.c_str(),
              outcome.result["timing"]["wall_s"].get<double>(), o.out.c_str());
  for (const auto& a : outcome.artifacts) {
    std::printf("  %-24s %-18s %s\n", a.name.c_str(), a.content_type.c_str(),
                Size(out / a.name).c_str());
  }
  return kExitOk;
}

}  // namespace

Command AddRunCommand(CLI::App& root) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* app = root.add_subcommand(
      "run", "Run a job spec (JSON, docs/jobs.md): its result and artifacts go into --out");
  app->add_option("spec", o->spec, "Job spec file (JSON)")->required();
  app->add_option("--out", o->out, "Output directory (created if missing)")->required();
  app->add_option("--workers", o->workers, "Worker threads (0: one per core)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  app->add_flag("--resume", o->resume,
                "Continue from the checkpoint in --out (jobs that have one)");
  app->add_flag("--stdin-cancel", o->stdin_cancel,
                "Cancel (as Ctrl-C) when stdin says \"cancel\": for a parent process");
  app->add_flag("--progress-json", o->progress_json,
                "Progress as JSON lines on stdout ({\"progress\": 0..1, \"message\": ...})");
  return {app, [o] { return RunRun(*o); }};
}

}  // namespace hexapod::cli
