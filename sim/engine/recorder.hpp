#pragma once
// Per-step CSV recording of a run (the `hexapod simulate --csv` columns, docs/data.md).

#include <array>
#include <ostream>
#include <string>
#include <vector>

#include "sim/engine/simulation.hpp"

namespace hexapod {

/// Column names, in order.
std::vector<std::string> RecorderColumns();

/// Writes one CSV row per recorded step. Numbers are fixed point with 6 decimals (trailing zeros
/// dropped), so identical runs give byte-identical files. Rows are formatted into a reused
/// buffer and written in blocks: recording adds no allocation per step.
class CsvRecorder {
 public:
  /// `every`: record one step in `every` (≥ 1). Writes the header at once.
  CsvRecorder(std::ostream& out, int every = 1);
  ~CsvRecorder();
  CsvRecorder(const CsvRecorder&) = delete;
  CsvRecorder& operator=(const CsvRecorder&) = delete;

  /// Records the simulation's current step if it is one of every N-th (step 0 included).
  void Record(const Simulation& sim);
  /// Writes buffered rows to the stream and flushes it.
  void Flush();
  std::int64_t rows() const { return rows_; }

 private:
  std::ostream& out_;
  int every_;
  std::int64_t rows_ = 0;
  std::string buffer_;
  static constexpr std::size_t kMaxRowBytes = 8192;  // 130 fields × at most 33 characters
  std::array<char, kMaxRowBytes> row_;
};

}  // namespace hexapod
