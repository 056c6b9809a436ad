#pragma once
// A one-line progress bar on stderr, shown only when stderr is a terminal.

#include <chrono>
#include <string>

namespace hexapod::cli {

class ProgressBar {
 public:
  /// `total` in the caller's unit (e.g. simulated seconds), `unit` printed after the counts.
  ProgressBar(std::string label, double total, std::string unit);
  ~ProgressBar();
  /// Cheap to call every step: redraws at most 10 times a second.
  void Update(double done, const std::string& note = "");
  /// Draws 100 % and ends the line.
  void Finish();
  bool enabled() const { return enabled_; }

 private:
  void Draw(double done, const std::string& note);

  std::string label_;
  double total_;
  std::string unit_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace hexapod::cli
