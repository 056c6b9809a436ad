#include "server/cli/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hexapod::cli {

ProgressBar::ProgressBar(std::string label, double total, std::string unit)
    : label_(std::move(label)),
      total_(total),
      unit_(std::move(unit)),
      enabled_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

ProgressBar::~ProgressBar() {
  if (enabled_ && !finished_) std::fputc('\n', stderr);
}

void ProgressBar::Update(double done, const std::string& note) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  Draw(done, note);
}

void ProgressBar::Finish() {
  if (!enabled_ || finished_) return;
  Draw(total_, "");
  std::fputc('\n', stderr);
  finished_ = true;
}

void ProgressBar::Draw(double done, const std::string& note) {
  constexpr int kWidth = 30;
  const double frac = total_ > 0 ? std::clamp(done / total_, 0.0, 1.0) : 1.0;
  const int filled = static_cast<int>(std::lround(frac * kWidth));
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = frac > 1e-6 ? elapsed * (1.0 - frac) / frac : 0.0;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\r%s [%s] %3.0f%% %.1f/%.1f %s  %.0fs left %s\033[K", label_.c_str(),
               bar.c_str(), 100.0 * frac, done, total_, unit_.c_str(), eta, note.c_str());
  std::fflush(stderr);
}

}  // namespace hexapod::cli
