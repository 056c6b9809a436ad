#include "api/json_codec.hpp"

#include <cmath>
#include <set>

namespace hexapod::api {
namespace {

using nlohmann::json;

double Number(const json& j, const std::string& path) {
  if (!j.is_number()) throw CodecError(path + ": expected a number, got " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw CodecError(path + ": must be finite");
  return v;
}

void RejectUnknownKeys(const json& j, const std::set<std::string>& known, const std::string& path) {
  for (const auto& [key, _] : j.items()) {
    if (!known.contains(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw CodecError(path + ": unknown key '" + key + "' (expected one of: " + list + ")");
    }
  }
}

GaitPoint PointFromJson(const json& j, const std::string& path) {
  if (j.is_array()) {
    if (j.size() != 3) throw CodecError(path + ": expected [hip1_deg, hip2_deg, knee_deg]");
    return {Number(j[0], path + "[0]"), Number(j[1], path + "[1]"), Number(j[2], path + "[2]")};
  }
  if (!j.is_object()) throw CodecError(path + ": expected an object or a 3-number array");
  RejectUnknownKeys(j, {"hip1_deg", "hip2_deg", "knee_deg"}, path);
  for (const char* k : {"hip1_deg", "hip2_deg", "knee_deg"}) {
    if (!j.contains(k)) throw CodecError(path + ": missing '" + k + "'");
  }
  return {Number(j["hip1_deg"], path + ".hip1_deg"), Number(j["hip2_deg"], path + ".hip2_deg"),
          Number(j["knee_deg"], path + ".knee_deg")};
}

json Optional(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

}  // namespace

json ToJson(const GaitPoint& p) {
  return {{"hip1_deg", p.hip1_deg}, {"hip2_deg", p.hip2_deg}, {"knee_deg", p.knee_deg}};
}

json ToJson(const GaitParams& p) {
  return {{"stance_start", ToJson(p.stance_start)},
          {"stance_end", ToJson(p.stance_end)},
          {"swing_mid", ToJson(p.swing_mid)},
          {"stance_mid_hip1_deg", p.stance_mid_hip1_deg},
          {"tolerance_deg", p.tolerance_deg},
          {"first_swing", p.first_swing == TripodGroup::kA ? "A" : "B"}};
}

json ToJson(const PhysicsConfig& p) {
  return {{"dt_s", p.dt_s},
          {"solver", SolverName(p.solver)},
          {"quick_iterations", p.quick_iterations},
          {"gravity_z", p.gravity_z},
          {"world_erp", p.world_erp},
          {"world_cfm", p.world_cfm},
          {"contact",
           {{"mu", p.contact.mu},
            {"soft_erp", p.contact.soft_erp},
            {"soft_cfm", p.contact.soft_cfm},
            {"bounce", p.contact.bounce},
            {"bounce_vel", p.contact.bounce_vel},
            {"max_contacts", p.contact.max_contacts}}},
          {"contact_threshold_n", p.contact_threshold_n},
          {"seed", p.seed}};
}

json ToJson(const GaitMetrics& m) {
  return {{"duration_s", m.duration_s},
          {"steady_start_s", m.steady_start_s},
          {"distance_m", m.distance_m},
          {"steady_distance_m", m.steady_distance_m},
          {"speed_m_per_min", m.speed_m_per_min},
          {"lateral_drift_m_per_m", m.lateral_drift_m_per_m},
          {"heading_change_deg", m.heading_change_deg},
          {"cycle_period_s", m.cycle_period_s},
          {"cycle_period_cv", m.cycle_period_cv},
          {"cycles", m.cycles},
          {"touchdown_spread_s", m.touchdown_spread_s},
          {"time_to_stable_s", Optional(m.time_to_stable_s)},
          {"min_body_height_m", m.min_body_height_m},
          {"mean_body_height_m", m.mean_body_height_m},
          {"body_height_std_m", m.body_height_std_m},
          {"max_roll_deg", m.max_roll_deg},
          {"max_pitch_deg", m.max_pitch_deg},
          {"max_tilt_deg", m.max_tilt_deg},
          {"fell", m.fell},
          {"fall_time_s", Optional(m.fall_time_s)},
          {"fall_distance_m", Optional(m.fall_distance_m)},
          {"mean_abs_torque_nm", m.mean_abs_torque_nm},
          {"energy_j", m.energy_j},
          {"energy_j_per_m", m.energy_j_per_m},
          {"stance_load_n", m.stance_load_n}};
}

GaitParams GaitParamsFromJson(const json& j, const GaitParams& base) {
  if (!j.is_object()) throw CodecError("gait: expected a JSON object");
  RejectUnknownKeys(j,
                    {"stance_start", "stance_end", "swing_mid", "stance_mid_hip1_deg",
                     "tolerance_deg", "first_swing"},
                    "gait");
  GaitParams p = base;
  if (j.contains("stance_start"))
    p.stance_start = PointFromJson(j["stance_start"], "gait.stance_start");
  if (j.contains("stance_end")) p.stance_end = PointFromJson(j["stance_end"], "gait.stance_end");
  if (j.contains("swing_mid")) p.swing_mid = PointFromJson(j["swing_mid"], "gait.swing_mid");
  if (j.contains("stance_mid_hip1_deg")) {
    p.stance_mid_hip1_deg = Number(j["stance_mid_hip1_deg"], "gait.stance_mid_hip1_deg");
  }
  if (j.contains("tolerance_deg"))
    p.tolerance_deg = Number(j["tolerance_deg"], "gait.tolerance_deg");
  if (j.contains("first_swing")) {
    const json& g = j["first_swing"];
    if (g == "A") {
      p.first_swing = TripodGroup::kA;
    } else if (g == "B") {
      p.first_swing = TripodGroup::kB;
    } else {
      throw CodecError("gait.first_swing: expected \"A\" or \"B\", got " + g.dump());
    }
  }
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    throw CodecError(e.what());
  }
  return p;
}

json ParseJson(std::string_view text, const std::string& what) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw CodecError(what + ": not valid JSON (" + e.what() + ")");
  }
}

// --- terrain ---------------------------------------------------------------------------------

json ToJson(const TerrainSpec& t) {
  json j = {{"kind", TerrainKindName(t.kind)}};
  switch (t.kind) {
    case TerrainKind::kFlat:
      break;
    case TerrainKind::kBoxes:
      j["height_m"] = t.height_m;
      j["seed"] = t.seed;
      j["density_per_m2"] = t.density_per_m2;
      j["box_size_m"] = t.box_size_m;
      break;
    case TerrainKind::kHeightField:
      j["height_m"] = t.height_m;
      j["seed"] = t.seed;
      j["cell_m"] = t.cell_m;
      break;
    case TerrainKind::kSlope:
      j["slope_deg"] = t.slope_deg;
      break;
  }
  return j;
}

TerrainSpec TerrainSpecFromJson(const json& j, const std::string& path) {
  if (!j.is_object()) throw CodecError(path + ": expected a JSON object");
  if (!j.contains("kind") || !j["kind"].is_string()) {
    throw CodecError(path + ".kind: expected \"flat\", \"boxes\", \"heightfield\" or \"slope\"");
  }
  TerrainSpec t;
  const std::string kind = j["kind"].get<std::string>();
  std::set<std::string> keys{"kind"};
  if (kind == "flat") {
    t.kind = TerrainKind::kFlat;
  } else if (kind == "boxes") {
    t.kind = TerrainKind::kBoxes;
    keys.insert({"height_m", "seed", "density_per_m2", "box_size_m"});
  } else if (kind == "heightfield") {
    t.kind = TerrainKind::kHeightField;
    keys.insert({"height_m", "seed", "cell_m"});
  } else if (kind == "slope") {
    t.kind = TerrainKind::kSlope;
    keys.insert("slope_deg");
  } else {
    throw CodecError(path + ".kind: expected flat, boxes, heightfield or slope, got '" + kind +
                     "'");
  }
  RejectUnknownKeys(j, keys, path + " (" + kind + ")");
  if (j.contains("height_m")) t.height_m = Number(j["height_m"], path + ".height_m");
  if (j.contains("density_per_m2"))
    t.density_per_m2 = Number(j["density_per_m2"], path + ".density_per_m2");
  if (j.contains("box_size_m")) t.box_size_m = Number(j["box_size_m"], path + ".box_size_m");
  if (j.contains("cell_m")) t.cell_m = Number(j["cell_m"], path + ".cell_m");
  if (j.contains("slope_deg")) t.slope_deg = Number(j["slope_deg"], path + ".slope_deg");
  if (j.contains("seed")) {
    const json& s = j["seed"];
    if (!s.is_number_unsigned() || s.get<std::uint64_t>() > 0xffffffffULL) {
      throw CodecError(path + ".seed: expected an integer in [0, 4294967295], got " + s.dump());
    }
    t.seed = s.get<std::uint32_t>();
  }
  try {
    t.Validate();
  } catch (const std::invalid_argument& e) {
    throw CodecError(path + ": " + e.what());
  }
  return t;
}

json ToJson(const TerrainWalk& w) {
  const GaitMetrics& m = w.metrics;
  return {{"height_m", w.height_m},
          {"seed", w.seed},
          {"passed", w.passed},
          {"fell", w.fell},
          {"fall_time_s", m.fall_time_s ? json(*m.fall_time_s) : json(nullptr)},
          {"diverged", w.divergence.has_value()},
          {"divergence", w.divergence
                             ? json{{"t_s", w.divergence->t_s}, {"reason", w.divergence->reason}}
                             : json(nullptr)},
          {"distance_m", w.distance_m},
          {"speed_m_per_min", w.speed_m_per_min},
          {"heading_change_deg", w.heading_change_deg},
          {"lateral_drift_m_per_m", m.lateral_drift_m_per_m},
          {"max_tilt_deg", m.max_tilt_deg},
          {"min_body_height_m", m.min_body_height_m},
          {"mean_body_height_m", m.mean_body_height_m},
          {"cycle_period_s", m.cycle_period_s}};
}

json ToJson(const TerrainHeightSummary& s) {
  return {{"height_m", s.height_m},
          {"walks", s.walks},
          {"passed", s.passed},
          {"falls", s.falls},
          {"pass_rate", s.pass_rate},
          {"median_speed_m_per_min", s.median_speed_m_per_min},
          {"median_heading_change_deg", s.median_heading_change_deg},
          {"median_abs_heading_change_deg", s.median_abs_heading_change_deg}};
}

json TerrainSuiteToJson(const TerrainSuiteSpec& spec, const TerrainSuiteResult& r) {
  json summary = json::array(), walks = json::array();
  for (const auto& s : r.heights) summary.push_back(ToJson(s));
  for (const auto& w : r.walks) walks.push_back(ToJson(w));
  json terrain = ToJson(spec.terrain);  // the template: height and seed vary per walk
  terrain.erase("height_m");
  terrain.erase("seed");
  return {{"kind", TerrainKindName(spec.terrain.kind)},
          {"terrain", terrain},
          {"heights_m", spec.heights_m},
          {"seeds", spec.seeds},
          {"first_seed", spec.first_seed},
          {"seconds", spec.seconds},
          {"pass_fraction", spec.pass_fraction},
          {"flat", ToJson(r.flat)},
          {"flat_distance_m", r.flat.distance_m},
          {"pass_distance_m", r.pass_distance_m},
          {"summary", summary},
          {"walks", walks}};
}

}  // namespace hexapod::api
