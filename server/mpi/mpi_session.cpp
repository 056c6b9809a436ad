// MPI: the session (start, peers, SIGTERM, stop), rank 0's evaluator and the worker loop.
//
// Messages (bytes; integers are uint64 in this machine's order, numbers are doubles as they are
// in memory, so they arrive bit for bit; every rank runs the same build):
//   task   0 → w   task id, kind, context          (before the first work of a task)
//   work   0 → w   task, batch, first index, n, n input sizes, the inputs
//   result w → 0   task, batch, first index, n, n result sizes, the results
//   error  w → 0   task, batch, message            (an item or its context failed)
//   stop   0 → w   (empty)                          the worker answers bye and finalises
// Both sides poll (MPI_Iprobe, MPI_Test) with a short growing sleep instead of blocking:
// OpenMPI's blocking calls spin, and a waiting rank must leave its core to the evaluating ones.

#include "server/mpi/mpi_session.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

namespace hexapod::mpi {
namespace {

using Clock = std::chrono::steady_clock;

enum Tag : int { kTask = 1, kWork = 2, kResult = 3, kError = 4, kStop = 5, kBye = 6 };

// Batches are cut so that each worker gets about this many chunks: small enough that the last
// ones even out fast and slow ranks, large enough that tiny items (a sweep's pairs take about a
// millisecond) are not one message each.
constexpr std::size_t kChunksPerWorker = 16;
// A SIGTERMed worker does not leave before rank 0 (or this long, for a launcher that never sends
// SIGKILL): OpenMPI's mpirun kills the remaining ranks at once when the others have ended, which
// would cut rank 0's checkpoint short; and rank 0 tells the rank that died first from the ranks
// being stopped by which are still there.
constexpr auto kWorkerLinger = std::chrono::seconds(30);
// Rank 0 gives the workers this long to acknowledge stop (one item's time, at most) at the end.
constexpr auto kStopTimeout = std::chrono::seconds(120);

// The launcher's SIGTERM. A lock-free atomic may be stored to from a signal handler.
std::atomic<bool> g_terminated{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void OnTerminate(int) { g_terminated.store(true); }

void Check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, length));
}

// Sleeps 20 µs, then twice as long each time up to 1 ms, until Reset().
class Backoff {
 public:
  void Wait() {
    std::this_thread::sleep_for(std::chrono::microseconds(us_));
    us_ = std::min(us_ * 2, 1000);
  }
  void Reset() { us_ = 20; }

 private:
  int us_ = 20;
};

class Writer {
 public:
  Writer& U64(std::uint64_t v) { return Raw(&v, sizeof v); }
  Writer& Numbers(const std::vector<double>& v) { return Raw(v.data(), v.size() * sizeof(double)); }
  Writer& Text(std::string_view s) {
    U64(s.size());
    return Raw(s.data(), s.size());
  }
  Writer& Rest(std::string_view s) { return Raw(s.data(), s.size()); }
  std::vector<char> Take() { return std::move(bytes_); }

 private:
  Writer& Raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    bytes_.insert(bytes_.end(), c, c + n);
    return *this;
  }
  std::vector<char> bytes_;
};

class Reader {
 public:
  explicit Reader(const std::vector<char>& bytes) : at_(bytes.data()), end_(at_ + bytes.size()) {}
  std::uint64_t U64() {
    std::uint64_t v = 0;
    Raw(&v, sizeof v);
    return v;
  }
  std::vector<double> Numbers(std::uint64_t n) {
    if (n > static_cast<std::uint64_t>(end_ - at_) / sizeof(double)) Truncated();
    std::vector<double> v(n);
    Raw(v.data(), n * sizeof(double));
    return v;
  }
  std::string Text() {
    const std::uint64_t n = U64();
    if (n > static_cast<std::uint64_t>(end_ - at_)) Truncated();
    std::string s(at_, n);
    at_ += n;
    return s;
  }
  std::string Rest() {
    std::string s(at_, end_);
    at_ = end_;
    return s;
  }

 private:
  void Raw(void* p, std::size_t n) {
    if (n > static_cast<std::size_t>(end_ - at_)) Truncated();
    std::memcpy(p, at_, n);
    at_ += n;
  }
  [[noreturn]] static void Truncated() { throw std::runtime_error("MPI: a truncated message"); }
  const char* at_;
  const char* end_;
};

// n items: their sizes, then their numbers.
void WriteItems(Writer& w, const std::vector<ItemData>& items, std::size_t first, std::size_t n) {
  for (std::size_t i = first; i < first + n; ++i) w.U64(items.empty() ? 0 : items[i].size());
  for (std::size_t i = first; i < first + n && !items.empty(); ++i) w.Numbers(items[i]);
}
std::vector<ItemData> ReadItems(Reader& r, std::uint64_t n) {
  std::vector<std::uint64_t> sizes(n);
  for (auto& s : sizes) s = r.U64();
  std::vector<ItemData> items;
  items.reserve(n);
  for (std::uint64_t s : sizes) items.push_back(r.Numbers(s));
  return items;
}

// Every rank's host and pid, gathered at the start: rank 0 names failed ranks with them.
struct PeerRecord {
  std::int64_t pid = 0;
  char host[120] = {};
};

// A process on this host that has ended (gone, or a zombie its parent has not reaped yet).
bool ProcessGone(std::int64_t pid) {
  if (::kill(static_cast<pid_t>(pid), 0) != 0) return errno == ESRCH;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto paren = text.rfind(')');
  if (paren == std::string::npos || paren + 2 >= text.size()) return false;
  const char state = text[paren + 2];
  return state == 'Z' || state == 'X';
}

bool EnvSet(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0';
}

}  // namespace

bool LaunchedByMpi() {
  if (const char* force = std::getenv("HEXAPOD_MPI"); force != nullptr && *force != '\0') {
    return std::string_view(force) != "0";
  }
  return EnvSet("OMPI_COMM_WORLD_SIZE") || EnvSet("PMIX_RANK") || EnvSet("PMI_RANK") ||
         EnvSet("PMI_SIZE");
}

bool RunsUnderMpi(std::string_view command) {
  return command == "evolve" || command == "sweep" || command == "run";
}

// --- the session ---------------------------------------------------------------------------------

struct MpiSession::Impl {
  int rank = 0;
  int size = 1;
  std::vector<PeerRecord> peers;  // by rank
  bool finalized = false;

  // Rank 0's bookkeeping.
  std::vector<std::uint64_t> busy;     // per rank: the batch it is evaluating, 0 when idle
  std::vector<std::uint64_t> task_of;  // per rank: the task it last received
  std::uint64_t last_task = 0, last_batch = 0;
  struct PendingSend {
    std::shared_ptr<const std::vector<char>> bytes;
    MPI_Request request = MPI_REQUEST_NULL;
  };
  std::list<PendingSend> sends;  // in flight; their buffers live until they complete
  std::string stop_reason;
  bool lost = false;  // rank 0 saw a worker on its host end: it stops the run itself
  Clock::time_point checked_workers;

  // Starts a send and keeps its buffer until it completes (ReapSends).
  void Send(int to, int tag, std::shared_ptr<const std::vector<char>> bytes) {
    PendingSend& s = sends.emplace_back();
    s.bytes = std::move(bytes);
    Check(MPI_Isend(s.bytes->data(), static_cast<int>(s.bytes->size()), MPI_BYTE, to, tag,
                    MPI_COMM_WORLD, &s.request),
          "MPI_Isend");
    ReapSends();
  }
  void Send(int to, int tag, std::vector<char> bytes) {
    Send(to, tag, std::make_shared<const std::vector<char>>(std::move(bytes)));
  }
  void ReapSends() {
    for (auto it = sends.begin(); it != sends.end();) {
      int done = 0;
      Check(MPI_Test(&it->request, &done, MPI_STATUS_IGNORE), "MPI_Test");
      it = done ? sends.erase(it) : std::next(it);
    }
  }
  // A message from `from` (MPI_ANY_SOURCE) waiting to be received?
  bool Poll(int from, MPI_Status& status) {
    int flag = 0;
    Check(MPI_Iprobe(from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status), "MPI_Iprobe");
    return flag != 0;
  }
  std::vector<char> Receive(const MPI_Status& probed) {
    int count = 0;
    Check(MPI_Get_count(&probed, MPI_BYTE, &count), "MPI_Get_count");
    std::vector<char> bytes(static_cast<std::size_t>(count));
    Check(MPI_Recv(bytes.data(), count, MPI_BYTE, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE),
          "MPI_Recv");
    return bytes;
  }
  std::string Where(int r) const {
    return "rank " + std::to_string(r) + " (pid " + std::to_string(peers[r].pid) + " on " +
           peers[r].host + ")";
  }

  // The workers on this host that have ended.
  std::vector<int> GoneWorkers(bool& remote) const {
    std::vector<int> gone;
    remote = false;
    for (int r = 1; r < size; ++r) {
      if (std::strcmp(peers[r].host, peers[0].host) != 0) {
        remote = true;
      } else if (ProcessGone(peers[r].pid)) {
        gone.push_back(r);
      }
    }
    return gone;
  }
  std::string Died(const std::vector<int>& gone) const {
    std::string text = "worker ";
    for (std::size_t i = 0; i < gone.size(); ++i) text += (i ? ", " : "") + Where(gone[i]);
    return text + " died";
  }

  // Rank 0 while it waits for results: has a worker on this host ended? Then the run stops
  // here at once, whatever the launcher does (some never stop the other ranks).
  bool WorkerLost(bool now_please = false) {
    if (lost) return true;
    const auto now = Clock::now();
    if (!now_please && now - checked_workers < std::chrono::milliseconds(200)) return false;
    checked_workers = now;
    bool remote = false;
    const std::vector<int> gone = GoneWorkers(remote);
    if (gone.empty()) return false;
    lost = true;
    stop_reason = Died(gone) + ", and rank 0 stopped the run";
    return true;
  }

  // Rank 0, once the launcher's SIGTERM arrived: which workers on this host had already ended?
  // The ones the launcher is stopping stay until rank 0 has gone, the failed one is gone.
  void NoteStop() {
    if (!stop_reason.empty()) return;
    bool remote = false;
    const std::vector<int> gone = GoneWorkers(remote);
    if (!gone.empty()) {
      stop_reason = Died(gone) + ", and the MPI launcher stopped the run";
    } else if (remote) {
      stop_reason =
          "the MPI launcher stopped the run (SIGTERM): a worker rank on another node may have "
          "failed (the launcher's message names it), or the run was cancelled";
    } else {
      stop_reason =
          "the MPI launcher stopped the run (SIGTERM) while every worker rank was running: it "
          "was interrupted or cancelled";
    }
  }

  // Rank 0 at the end: every worker says bye, then MPI finalises.
  void StopWorkers() {
    for (int r = 1; r < size; ++r) Send(r, kStop, std::vector<char>{});
    std::vector<bool> bye(static_cast<std::size_t>(size), false);
    int byes = 0;
    Backoff wait;
    const auto deadline = Clock::now() + kStopTimeout;
    auto checked = Clock::now();
    while (byes < size - 1 || !sends.empty()) {
      if (g_terminated) return;  // the launcher is ending the run: leave without finalising
      if (Clock::now() - checked > std::chrono::milliseconds(200)) {
        // A worker on this node that ended without its bye will never send it: leave too.
        checked = Clock::now();
        for (int r = 1; r < size; ++r) {
          if (!bye[r] && std::strcmp(peers[r].host, peers[0].host) == 0 &&
              ProcessGone(peers[r].pid)) {
            return;
          }
        }
      }
      if (Clock::now() > deadline) {
        std::fprintf(stderr, "hexapod: MPI worker ranks did not stop within %lld s; aborting\n",
                     static_cast<long long>(kStopTimeout.count()));
        MPI_Abort(MPI_COMM_WORLD, 1);
      }
      ReapSends();
      MPI_Status status;
      if (Poll(MPI_ANY_SOURCE, status)) {
        Receive(status);  // results of an abandoned batch are dropped
        if (status.MPI_TAG == kBye && !bye[status.MPI_SOURCE]) {
          bye[status.MPI_SOURCE] = true;
          ++byes;
        }
        wait.Reset();
      } else {
        wait.Wait();
      }
    }
    MPI_Finalize();
    finalized = true;
  }
};

// --- rank 0's evaluator --------------------------------------------------------------------------

namespace {

class MpiEvaluator final : public BatchEvaluator {
 public:
  MpiEvaluator(MpiSession::Impl& session, std::uint64_t task, std::string_view kind,
               const std::string& context)
      : s_(session),
        task_(task),
        message_(std::make_shared<const std::vector<char>>(
            Writer().U64(task).Text(kind).Rest(context).Take())) {}

  bool Evaluate(std::size_t count, const std::vector<ItemData>& inputs, const ItemFn&,
                std::vector<ItemData>& results, const ProgressFn& progress,
                const CancelToken* cancel) override {
    if (!inputs.empty() && inputs.size() != count) {
      throw std::invalid_argument("Evaluate: inputs must be empty or one per item");
    }
    results.assign(count, {});
    const std::uint64_t batch = ++s_.last_batch;
    const std::size_t workers = static_cast<std::size_t>(s_.size - 1);
    const std::size_t chunk = std::max<std::size_t>(1, count / (kChunksPerWorker * workers));
    std::size_t next = 0, done = 0;
    auto last_report = Clock::now();
    Backoff wait;
    while (done < count) {
      if (g_terminated) {
        s_.NoteStop();
        return false;
      }
      if (cancel != nullptr && cancel->load()) return false;
      if (s_.WorkerLost()) return false;
      // Hand the next chunk to every idle worker (the task first, if it has not had it).
      for (int r = 1; r < s_.size && next < count; ++r) {
        if (s_.busy[r] != 0) continue;
        if (s_.task_of[r] != task_) {
          s_.Send(r, kTask, message_);
          s_.task_of[r] = task_;
        }
        const std::size_t n = std::min(chunk, count - next);
        Writer w;
        w.U64(task_).U64(batch).U64(next).U64(n);
        WriteItems(w, inputs, next, n);
        s_.Send(r, kWork, w.Take());
        s_.busy[r] = batch;
        next += n;
      }
      s_.ReapSends();
      MPI_Status status;
      if (!s_.Poll(MPI_ANY_SOURCE, status)) {
        wait.Wait();
        continue;
      }
      wait.Reset();
      const int from = status.MPI_SOURCE;
      const std::vector<char> bytes = s_.Receive(status);
      Reader r(bytes);
      if (status.MPI_TAG != kResult && status.MPI_TAG != kError) {
        throw std::runtime_error("MPI: unexpected message (tag " + std::to_string(status.MPI_TAG) +
                                 ") from " + s_.Where(from));
      }
      r.U64();  // task
      const std::uint64_t of = r.U64();
      s_.busy[from] = 0;
      if (status.MPI_TAG == kError) {
        throw std::runtime_error("MPI worker " + s_.Where(from) + ": " + r.Rest());
      }
      if (of != batch) continue;  // a late result of an abandoned batch
      const std::uint64_t first = r.U64(), n = r.U64();
      std::vector<ItemData> items = ReadItems(r, n);
      if (first + n > count) throw std::runtime_error("MPI: a result outside the batch");
      for (std::uint64_t i = 0; i < n; ++i) results[first + i] = std::move(items[i]);
      done += n;
      if (progress && Clock::now() - last_report > std::chrono::milliseconds(100)) {
        progress(done, count);
        last_report = Clock::now();
      }
    }
    if (progress) progress(done, count);
    return true;
  }

 private:
  MpiSession::Impl& s_;
  std::uint64_t task_;
  std::shared_ptr<const std::vector<char>> message_;  // the task message, shared by every send
};

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) {
    throw std::runtime_error("MPI_Init_thread failed");
  }
  // Errors come back as codes (Check turns them into exceptions) instead of aborting silently.
  Check(MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
  Check(MPI_Comm_rank(MPI_COMM_WORLD, &s.rank), "MPI_Comm_rank");
  Check(MPI_Comm_size(MPI_COMM_WORLD, &s.size), "MPI_Comm_size");

  PeerRecord me;
  me.pid = ::getpid();
  ::gethostname(me.host, sizeof me.host - 1);
  s.peers.resize(static_cast<std::size_t>(s.size));
  Check(
      MPI_Allgather(&me, sizeof me, MPI_BYTE, s.peers.data(), sizeof me, MPI_BYTE, MPI_COMM_WORLD),
      "MPI_Allgather");
  s.busy.assign(static_cast<std::size_t>(s.size), 0);
  s.task_of.assign(static_cast<std::size_t>(s.size), 0);

  // For tests and debugging: every rank writes DIR/rank-N.pid ("PID HOST").
  if (const char* dir = std::getenv("HEXAPOD_MPI_PID_DIR"); dir != nullptr && *dir != '\0') {
    std::ofstream(std::filesystem::path(dir) / ("rank-" + std::to_string(s.rank) + ".pid"))
        << me.pid << ' ' << me.host << '\n';
  }
  std::signal(SIGTERM, OnTerminate);
}

MpiSession::~MpiSession() {
  Impl& s = *impl_;
  if (s.finalized) return;
  if (s.rank == 0 && !g_terminated && !s.lost) {
    try {
      s.StopWorkers();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hexapod: stopping the MPI workers: %s\n", e.what());
    }
  }
  // Otherwise the launcher is ending the run: the other ranks may be gone already, and
  // finalising would wait for them.
  std::fflush(nullptr);
}

int MpiSession::rank() const { return impl_->rank; }
int MpiSession::size() const { return impl_->size; }

int MpiSession::RunWorker() {
  Impl& s = *impl_;
  const auto leave = [](int code) {
    std::fflush(nullptr);
    std::_Exit(code);  // without MPI_Finalize, which would wait for rank 0
  };
  std::optional<Clock::time_point> terminated_at;
  Clock::time_point checked_rank0;
  const bool rank0_here = std::strcmp(s.peers[0].host, s.peers[s.rank].host) == 0;
  const auto check_terminated = [&] {
    if (!g_terminated) return;
    const auto now = Clock::now();
    if (!terminated_at) terminated_at = now;
    if (now - *terminated_at > kWorkerLinger) leave(128 + SIGTERM);
    if (rank0_here && now - checked_rank0 > std::chrono::milliseconds(100)) {
      checked_rank0 = now;
      if (ProcessGone(s.peers[0].pid)) leave(128 + SIGTERM);
    }
  };
  // Sends and waits for the send to complete (rank 0 always receives, or the run is ending).
  const auto send = [&](int tag, std::vector<char> bytes) {
    MPI_Request request;
    Check(MPI_Isend(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, tag, MPI_COMM_WORLD,
                    &request),
          "MPI_Isend");
    Backoff wait;
    for (int done = 0;;) {
      Check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "MPI_Test");
      if (done) return;
      check_terminated();
      wait.Wait();
    }
  };

  try {
    std::uint64_t task = 0;
    ItemFn item;
    std::string task_error = "no task was received";
    Backoff wait;
    while (true) {
      check_terminated();
      MPI_Status status;
      if (!s.Poll(0, status)) {
        wait.Wait();
        continue;
      }
      wait.Reset();
      const std::vector<char> bytes = s.Receive(status);
      Reader r(bytes);
      if (status.MPI_TAG == kStop) {
        send(kBye, {});
        MPI_Finalize();
        s.finalized = true;
        return 0;
      }
      if (status.MPI_TAG == kTask) {
        task = r.U64();
        const std::string kind = r.Text();
        try {
          item = jobs::RemoteItem(kind, r.Rest());
          task_error.clear();
        } catch (const std::exception& e) {
          item = nullptr;
          task_error = e.what();
        }
        continue;
      }
      if (status.MPI_TAG != kWork) {
        throw std::runtime_error("unexpected message (tag " + std::to_string(status.MPI_TAG) +
                                 ") from rank 0");
      }
      const std::uint64_t of = r.U64(), batch = r.U64(), first = r.U64(), n = r.U64();
      const std::vector<ItemData> inputs = ReadItems(r, n);
      std::vector<ItemData> results;
      std::string error = of == task ? task_error : "work for a task it never received";
      for (std::uint64_t i = 0; i < n && error.empty(); ++i) {
        try {
          results.push_back(item(first + i, inputs[i]));
        } catch (const std::exception& e) {
          error = "item " + std::to_string(first + i) + ": " + e.what();
        }
      }
      if (!error.empty()) {
        send(kError, Writer().U64(of).U64(batch).Rest(error).Take());
        continue;
      }
      Writer w;
      w.U64(of).U64(batch).U64(first).U64(n);
      WriteItems(w, results, 0, n);
      send(kResult, w.Take());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexapod: MPI worker %s: %s\n", s.Where(s.rank).c_str(), e.what());
    leave(1);  // the launcher notices and ends the run; rank 0 checkpoints
  }
  return 1;
}

int MpiSession::Workers() const { return impl_->size - 1; }

std::string MpiSession::Describe() const {
  const int w = Workers();
  return std::to_string(w) + " MPI worker rank" + (w == 1 ? "" : "s");
}

std::unique_ptr<BatchEvaluator> MpiSession::Bind(std::string_view kind, std::string context) {
  if (impl_->rank != 0 || impl_->size < 2) {
    throw std::logic_error("MpiSession::Bind needs rank 0 and at least one worker rank");
  }
  return std::make_unique<MpiEvaluator>(*impl_, ++impl_->last_task, kind, context);
}

bool MpiSession::Stopped() const {
  // A job that stopped for another reason (a cancel) may have raced a worker's death: look.
  return g_terminated.load() || (impl_->rank == 0 && impl_->WorkerLost(true));
}

std::string MpiSession::StopReason() const {
  if (!Stopped()) return {};
  impl_->NoteStop();
  return impl_->stop_reason;
}

// --- main's use ----------------------------------------------------------------------------------

MpiMain::MpiMain(int& argc, char**& argv) {
  if (!LaunchedByMpi()) return;
  try {
    session_ = std::make_unique<MpiSession>(argc, argv);
    if (session_->rank() == 0) jobs::SetActiveRemoteBackend(session_.get());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexapod: cannot start MPI: %s\n", e.what());
    failed_ = true;
  }
}

MpiMain::~MpiMain() { jobs::SetActiveRemoteBackend(nullptr); }

bool MpiMain::worker() const { return failed_ || (session_ && session_->rank() > 0); }

int MpiMain::RunWorker() { return failed_ ? 1 : session_->RunWorker(); }

bool MpiMain::Allows(std::string_view command) const {
  if (!session_ || RunsUnderMpi(command)) return true;
  std::fprintf(stderr,
               "hexapod %.*s: does not run under MPI (evolve, sweep and run do); start it "
               "without mpirun or srun\n",
               static_cast<int>(command.size()), command.data());
  return false;
}

}  // namespace hexapod::mpi
