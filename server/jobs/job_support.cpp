#include "server/jobs/job_support.hpp"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "api/lcnn_codec.hpp"
#include "api/schema.hpp"
#include "api/session_codec.hpp"
#include "server/cli/joint_specs.hpp"
#include "server/cli/output_file.hpp"
#include "sim/control/lcnn_controller.hpp"
#include "sim/control/pid.hpp"
#include "sim/model/robot_spec.hpp"

namespace hexapod::jobs {
namespace {

using nlohmann::json;

// Parsed embedded schemas, kept for the life of the process.
const json& ParsedSchema(std::string_view name) {
  static std::mutex mutex;
  static auto* parsed = new std::map<std::string, json, std::less<>>;
  const std::lock_guard lock(mutex);
  auto it = parsed->find(name);
  if (it == parsed->end()) {
    it = parsed->emplace(std::string(name), json::parse(api::SchemaText(name))).first;
  }
  return it->second;
}

// The schema node a "$ref" names ("job_common.json#/definitions/picture", "#/x" inside `self`).
const json& Dereference(const std::string& ref, std::string_view self) {
  const std::size_t hash = ref.find('#');
  std::string document = ref.substr(0, hash);
  if (document.starts_with("./")) document.erase(0, 2);
  if (document.ends_with(".json")) document.resize(document.size() - 5);
  if (document.empty()) document = std::string(self);
  const std::string pointer = hash == std::string::npos ? "" : ref.substr(hash + 1);
  return ParsedSchema(document).at(json::json_pointer(pointer));
}

// A property schema's default, following "$ref"s (a default next to a "$ref" wins).
const json* DefaultOf(const json& property, std::string_view self, int depth = 0) {
  if (!property.is_object() || depth > 8) return nullptr;
  if (const auto it = property.find("default"); it != property.end()) return &*it;
  if (const auto ref = property.find("$ref"); ref != property.end() && ref->is_string()) {
    const std::string text = ref->get<std::string>();
    const std::size_t hash = text.find('#');
    std::string next = text.substr(0, hash);
    if (next.ends_with(".json")) next.resize(next.size() - 5);
    return DefaultOf(Dereference(text, self), next.empty() ? self : next, depth + 1);
  }
  return nullptr;
}

std::string Number(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

}  // namespace

json WithDefaults(const json& spec, std::string_view schema, std::string_view pointer) {
  json filled = spec;
  const json& node = ParsedSchema(schema).at(json::json_pointer(std::string(pointer)));
  if (!node.contains("properties")) return filled;
  for (const auto& [key, property] : node["properties"].items()) {
    if (filled.contains(key)) continue;
    if (const json* d = DefaultOf(property, schema)) filled[key] = *d;
  }
  return filled;
}

std::filesystem::path ResolveReference(const Resolver& resolve, const std::string& ref,
                                       std::string_view what, const std::string& field) {
  std::filesystem::path path;
  if (resolve) {
    try {
      path = resolve(ref, what);
    } catch (const std::exception& e) {
      // The resolver names the reference; the field says where it is in the spec.
      throw JobInputError(field + ": " + e.what());
    }
  } else {
    path = ref;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw JobInputError(field + ": cannot read " + std::string(what) + " '" + ref + "'");
  }
  return path;
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<int> SelectJoints(std::string_view selector) {
  for (JointKind kind : {JointKind::kHip1, JointKind::kHip2, JointKind::kKnee}) {
    if (selector == JointKindName(kind)) {
      std::vector<int> joints;
      for (int leg = 0; leg < kLegCount; ++leg) joints.push_back(JointIndex(leg, kind));
      return joints;
    }
  }
  // "leg1" is the API's spelling of the CLI's "leg1.*".
  if (selector.size() == 4 && selector.starts_with("leg")) {
    return cli::ParseJointSelector(std::string(selector) + ".*");
  }
  return cli::ParseJointSelector(selector);
}

std::vector<JointChoice> JointChoicesFromJson(const json& list, const std::string& field,
                                              const Resolver& resolve, bool load_models) {
  std::vector<JointChoice> choices;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& entry = list[i];
    const std::string at = field + "/" + std::to_string(i);
    JointChoice c;
    const std::string selector = entry.at("joint").get<std::string>();
    c.joints = InputCheck(at + "/joint", [&] { return SelectJoints(selector); });
    const std::string kind = entry.at("controller").get<std::string>();
    if (kind == "pid") {
      const PidGains gains = InputCheck(
          at + "/gains", [&] { return api::PidGainsFromJson(entry.at("gains"), "gains"); });
      c.controller = std::make_unique<PidController>(gains);
      c.text =
          selector + "=pid:" + Number(gains.kp) + "," + Number(gains.ki) + "," + Number(gains.kd);
      // The CLI's positional form cannot give an integral limit without a torque limit; the
      // text is for the run record, the spec itself is in the result.
      if (gains.torque_limit) c.text.append(",").append(Number(*gains.torque_limit));
      if (gains.torque_limit && gains.integral_limit) {
        c.text.append(",").append(Number(*gains.integral_limit));
      }
    } else if (kind == "lcnn") {
      const std::string ref = entry.at("model").get<std::string>();
      c.text = selector + "=lcnn:" + ref;
      if (!load_models) {
        choices.push_back(std::move(c));
        continue;
      }
      const auto path = ResolveReference(resolve, ref, "model", at + "/model");
      c.controller = InputCheck(at + "/model", [&] {
        return std::make_unique<LcnnController>(api::LoadLcnnModel(path.string()));
      });
    } else {
      throw JobInputError(at + "/controller: unknown controller '" + kind + "'");
    }
    choices.push_back(std::move(c));
  }
  return choices;
}

void ApplyJointChoices(const std::vector<JointChoice>& choices, ControllerSet& set) {
  for (const auto& c : choices) {
    for (int joint : c.joints) set.RequestSwap(joint, c.controller->Clone());
  }
}

std::vector<std::string> JointChoiceTexts(const std::vector<JointChoice>& choices) {
  std::vector<std::string> texts;
  for (const auto& c : choices) texts.push_back(c.text);
  return texts;
}

JobRun::JobRun(const JobContext& ctx) : ctx_(ctx) {}

std::string JobRun::Path(std::string_view name) const { return (ctx_.out_dir / name).string(); }

void JobRun::AddArtifact(std::string name, std::string content_type, std::string role) {
  artifacts_.push_back({std::move(name), std::move(content_type), std::move(role)});
}

void JobRun::WriteArtifact(const std::string& name, const std::string& content_type,
                           const std::string& role, const std::string& content) {
  cli::PendingFile file(Path(name));
  file.stream() << content;
  file.Commit();
  AddArtifact(name, content_type, role);
}

void JobRun::DrawPicture(const std::string& name,
                         const std::function<void(const std::string&)>& draw) {
  const std::string path = Path(name);
  try {
    draw(path);
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(path, ec);  // never leave half a picture behind
    Warn("no picture " + name + ": " + e.what());
    return;
  }
  AddArtifact(name, "image/png", "picture");
}

void JobRun::Progress(double fraction, std::string_view message) {
  if (!ctx_.progress) return;
  const auto now = std::chrono::steady_clock::now();
  if (reported_ && fraction < 1.0 && now - last_report_ < std::chrono::milliseconds(100)) return;
  reported_ = true;
  last_report_ = now;
  ctx_.progress(fraction < 0.0 ? 0.0 : fraction > 1.0 ? 1.0 : fraction, message);
}

void JobRun::CheckCancel() const {
  if (Cancelled()) throw JobCancelled();
}

ProgressFn CountProgress(JobRun& run, std::string unit) {
  return [&run, unit = std::move(unit)](std::size_t done, std::size_t total) {
    const double fraction =
        total == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(total);
    run.Progress(fraction, std::to_string(done) + "/" + std::to_string(total) + " " + unit);
  };
}

}  // namespace hexapod::jobs
