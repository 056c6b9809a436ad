#pragma once
// Numeric CSV tables (the recordings `hexapod record` writes) and file digests.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/learn/trainer.hpp"

namespace hexapod::cli {

struct CsvTable {
  std::vector<std::string> columns;
  Eigen::MatrixXd values;  ///< rows × columns
  /// Index of a column; throws std::invalid_argument naming the file and the column.
  Eigen::Index Column(const std::string& name) const;
  std::string path;
};

/// Reads a CSV whose cells are all numbers; throws std::invalid_argument naming the file, line
/// and column of the first bad cell.
CsvTable ReadNumericCsv(const std::string& path);

/// One joint's LCNN training set from a `hexapod record` table: inputs in0 … in{inputs−1} and
/// the torque. Throws std::invalid_argument when a column is missing.
Dataset JointDataset(const CsvTable& table, int joint, int inputs);
/// The same over several tables, their rows one after the other.
Dataset JointDataset(const std::vector<CsvTable>& tables, int joint, int inputs);

/// SHA-256 of a file's bytes, lower-case hex; throws std::runtime_error when unreadable.
std::string Sha256OfFile(const std::string& path);

}  // namespace hexapod::cli
