#include "server/cli/data_file.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "sim/model/robot_spec.hpp"

namespace hexapod::cli {

Eigen::Index CsvTable::Column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) {
    throw std::invalid_argument(path + ": no column '" + name + "'");
  }
  return it - columns.begin();
}

CsvTable ReadNumericCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot read '" + path + "'");
  CsvTable table;
  table.path = path;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw std::invalid_argument(path + ": empty file");
  for (std::size_t pos = 0, end; pos <= line.size(); pos = end + 1) {
    end = std::min(line.find(',', pos), line.size());
    table.columns.push_back(line.substr(pos, end - pos));
  }
  const std::size_t width = table.columns.size();
  std::vector<double> cells;
  std::size_t rows = 0;
  for (std::size_t line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    std::size_t col = 0;
    const char* p = line.data();
    const char* end = line.data() + line.size();
    while (true) {
      double v = 0.0;
      const auto r = std::from_chars(p, end, v);
      if (r.ec != std::errc() || col >= width) {
        throw std::invalid_argument(path + ":" + std::to_string(line_no) + ": column " +
                                    std::to_string(col + 1) +
                                    " is not a number or the row is too long");
      }
      cells.push_back(v);
      ++col;
      if (r.ptr == end) break;
      if (*r.ptr != ',') {
        throw std::invalid_argument(path + ":" + std::to_string(line_no) + ": bad text in column " +
                                    std::to_string(col));
      }
      p = r.ptr + 1;
    }
    if (col != width) {
      throw std::invalid_argument(path + ":" + std::to_string(line_no) + ": " +
                                  std::to_string(col) + " cells, the header has " +
                                  std::to_string(width));
    }
    ++rows;
  }
  if (rows == 0) throw std::invalid_argument(path + ": no data rows");
  table.values = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      cells.data(), static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(width));
  return table;
}

Dataset JointDataset(const CsvTable& table, int joint, int inputs) {
  const std::string prefix =
      "leg" + std::to_string(LegOf(joint)) + "_" + std::string(JointKindName(KindOf(joint)));
  Dataset d;
  d.x.resize(table.values.rows(), inputs);
  for (int i = 0; i < inputs; ++i) {
    d.x.col(i) = table.values.col(table.Column(prefix + "_in" + std::to_string(i)));
  }
  d.y = table.values.col(table.Column(prefix + "_torque_nm"));
  return d;
}

Dataset JointDataset(const std::vector<CsvTable>& tables, int joint, int inputs) {
  std::vector<Dataset> parts;
  Eigen::Index rows = 0;
  for (const auto& t : tables) {
    parts.push_back(JointDataset(t, joint, inputs));
    rows += parts.back().x.rows();
  }
  Dataset all;
  all.x.resize(rows, inputs);
  all.y.resize(rows);
  Eigen::Index at = 0;
  for (const auto& p : parts) {
    all.x.middleRows(at, p.x.rows()) = p.x;
    all.y.segment(at, p.y.size()) = p.y;
    at += p.x.rows();
  }
  return all;
}

std::string Sha256OfFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  const std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(),
                                                                    &EVP_MD_CTX_free);
  EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr);
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    EVP_DigestUpdate(ctx.get(), buf, static_cast<std::size_t>(in.gcount()));
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_DigestFinal_ex(ctx.get(), digest, &len);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned i = 0; i < len; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

}  // namespace hexapod::cli
