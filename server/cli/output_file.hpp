#pragma once
// Output files that never look complete before they are.

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace hexapod::cli {

/// A file written as NAME.partial and renamed to NAME by Commit(), so a reader never mistakes an
/// interrupted output for a finished one. Without Commit() the .partial file stays behind.
class PendingFile {
 public:
  /// Throws std::invalid_argument when the file cannot be created.
  explicit PendingFile(std::string path) : path_(std::move(path)), partial_(path_ + ".partial") {
    stream_.open(partial_, std::ios::binary | std::ios::trunc);
    if (!stream_) throw std::invalid_argument("cannot write '" + partial_ + "'");
  }
  std::ostream& stream() { return stream_; }
  void Commit() {
    stream_.close();
    if (!stream_) throw std::runtime_error("writing '" + partial_ + "' failed");
    std::filesystem::rename(partial_, path_);
  }
  const std::string& path() const { return path_; }
  const std::string& partial_path() const { return partial_; }

 private:
  std::string path_;
  std::string partial_;
  std::ofstream stream_;
};

}  // namespace hexapod::cli
