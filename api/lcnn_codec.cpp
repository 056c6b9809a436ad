#include "api/lcnn_codec.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/control/controller_set.hpp"
#include "sim/control/lcnn_controller.hpp"

namespace hexapod::api {
namespace {

using nlohmann::json;

const json& Field(const json& j, const char* key, const std::string& path) {
  if (!j.is_object() || !j.contains(key)) throw CodecError(path + ": missing '" + key + "'");
  return j[key];
}

double Number(const json& j, const std::string& path) {
  if (!j.is_number()) throw CodecError(path + ": expected a number, got " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw CodecError(path + ": must be finite");
  return v;
}

Eigen::VectorXd Vector(const json& j, std::size_t size, const std::string& path) {
  if (!j.is_array() || j.size() != size) {
    throw CodecError(path + ": expected an array of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i) {
    v[static_cast<Eigen::Index>(i)] = Number(j[i], path + "[" + std::to_string(i) + "]");
  }
  return v;
}

json Array(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace

json ToJson(const LcnnModel& m) {
  const LcnnShape& shape = m.net.shape();
  json params = json::array();
  for (Eigen::Index r = 0; r < m.net.params().rows(); ++r) {
    params.push_back(Array(m.net.params().row(r).transpose()));
  }
  const LcnnProvenance& p = m.provenance;
  return {{"format", kLcnnFormat},
          {"version", kLcnnFormatVersion},
          {"joint", m.joint},
          {"architecture",
           {{"inputs", shape.inputs},
            {"clusters", shape.clusters},
            {"slope", shape.slope},
            {"formula", "notes/lcnn.md: y = sum_mu v_mu sigma(k, sum_j l_muj - (n - 1/2))"},
            {"params_layout", "rows: W row-major (n*n), r (n), v (1); one column per cluster"},
            {"input_units", "deg, deg, deg, N, N, N, deg/s, deg/s, deg/s"}}},
          {"params", params},
          {"scaling",
           {{"in_offset", Array(m.scaling.in_offset)},
            {"in_scale", Array(m.scaling.in_scale)},
            {"out_offset", m.scaling.out_offset},
            {"out_scale", m.scaling.out_scale}}},
          {"provenance",
           {{"data_sha256", p.data_sha256},
            {"seed", p.seed},
            {"epochs", p.epochs},
            {"train_rows", p.train_rows},
            {"test_rows", p.test_rows},
            {"train_mse", p.train_mse},
            {"test_mse", p.test_mse},
            {"learning_rate", p.learning_rate},
            {"created_by", p.created_by}}}};
}

LcnnModel LcnnModelFromJson(const json& j) {
  if (!j.is_object()) throw CodecError("model: expected a JSON object");
  if (Field(j, "format", "model") != kLcnnFormat) {
    throw CodecError(std::string("model.format: expected \"") + kLcnnFormat + "\"");
  }
  const json& version = Field(j, "version", "model");
  if (!version.is_number_integer() || version.get<int>() != kLcnnFormatVersion) {
    throw CodecError("model.version: this build reads version " +
                     std::to_string(kLcnnFormatVersion) + ", the file has " + version.dump());
  }
  const json& arch = Field(j, "architecture", "model");
  LcnnShape shape;
  const json& inputs = Field(arch, "inputs", "model.architecture");
  const json& clusters = Field(arch, "clusters", "model.architecture");
  if (!inputs.is_number_integer() || !clusters.is_number_integer()) {
    throw CodecError("model.architecture: inputs and clusters must be integers");
  }
  shape.inputs = inputs.get<int>();
  shape.clusters = clusters.get<int>();
  shape.slope = Number(Field(arch, "slope", "model.architecture"), "model.architecture.slope");
  try {
    shape.Validate();
  } catch (const std::invalid_argument& e) {
    throw CodecError(std::string("model.architecture: ") + e.what());
  }

  const json& params = Field(j, "params", "model");
  const auto rows = static_cast<std::size_t>(shape.RowsPerCluster());
  if (!params.is_array() || params.size() != rows) {
    throw CodecError("model.params: expected " + std::to_string(rows) + " rows for " +
                     std::to_string(shape.inputs) + " inputs");
  }
  Eigen::MatrixXd w(shape.RowsPerCluster(), shape.clusters);
  for (std::size_t r = 0; r < rows; ++r) {
    w.row(static_cast<Eigen::Index>(r)) =
        Vector(params[r], static_cast<std::size_t>(shape.clusters),
               "model.params[" + std::to_string(r) + "]")
            .transpose();
  }

  LcnnModel m;
  m.net = Lcnn(shape, std::move(w));
  const json& sc = Field(j, "scaling", "model");
  const auto n = static_cast<std::size_t>(shape.inputs);
  m.scaling.in_offset =
      Vector(Field(sc, "in_offset", "model.scaling"), n, "model.scaling.in_offset");
  m.scaling.in_scale = Vector(Field(sc, "in_scale", "model.scaling"), n, "model.scaling.in_scale");
  m.scaling.out_offset =
      Number(Field(sc, "out_offset", "model.scaling"), "model.scaling.out_offset");
  m.scaling.out_scale = Number(Field(sc, "out_scale", "model.scaling"), "model.scaling.out_scale");
  const json& joint = Field(j, "joint", "model");
  if (!joint.is_string()) throw CodecError("model.joint: expected a joint name");
  m.joint = joint.get<std::string>();
  if (j.contains("provenance") && j["provenance"].is_object()) {
    const json& p = j["provenance"];
    m.provenance.data_sha256 = p.value("data_sha256", "");
    m.provenance.seed = p.value("seed", std::uint64_t{0});
    m.provenance.epochs = p.value("epochs", 0);
    m.provenance.train_rows = p.value("train_rows", std::size_t{0});
    m.provenance.test_rows = p.value("test_rows", std::size_t{0});
    m.provenance.train_mse = p.value("train_mse", 0.0);
    m.provenance.test_mse = p.value("test_mse", 0.0);
    m.provenance.learning_rate = p.value("learning_rate", 0.0);
    m.provenance.created_by = p.value("created_by", "");
  }
  try {
    m.Validate();
  } catch (const std::invalid_argument& e) {
    throw CodecError(std::string("model: ") + e.what());
  }
  return m;
}

LcnnModel LoadLcnnModel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CodecError("cannot read model file '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return LcnnModelFromJson(ParseJson(text.str(), path));
  } catch (const CodecError& e) {
    const std::string what = e.what();
    throw CodecError(what.rfind(path, 0) == 0 ? what : path + ": " + what);
  }
}

void SaveLcnnModel(const LcnnModel& model, const std::string& path) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw CodecError("cannot write model file '" + partial + "'");
    out << ToJson(model).dump(1) << '\n';
    if (!out) throw CodecError("writing '" + partial + "' failed");
  }
  std::filesystem::rename(partial, path);
}

void RegisterLcnnControllerKind() {
  ControllerRegistry::Instance().Register(
      "lcnn", [](std::string_view args, int /*joint*/) -> std::unique_ptr<JointController> {
        if (args.empty()) throw std::invalid_argument("lcnn needs a model file: lcnn:MODEL.json");
        return std::make_unique<LcnnController>(LoadLcnnModel(std::string(args)));
      });
}

}  // namespace hexapod::api
