// api/schema: the embedded schema files, validation against them, cross-file references, and
// problems reported as JSON pointers with messages.

#include "api/schema.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <thread>

namespace hexapod::api {
namespace {

using nlohmann::json;

// The problems of validating `doc` against `schema`; empty when it is valid.
std::vector<SchemaProblem> Problems(const std::string& schema, const json& doc) {
  try {
    Validate(schema, doc);
  } catch (const SchemaError& e) {
    EXPECT_EQ(e.schema(), schema);
    EXPECT_FALSE(e.problems().empty());
    return e.problems();
  }
  return {};
}

bool HasProblem(const std::vector<SchemaProblem>& problems, const std::string& path,
                const std::string& words) {
  return std::any_of(problems.begin(), problems.end(), [&](const SchemaProblem& p) {
    return p.path == path && p.message.find(words) != std::string::npos;
  });
}

std::string Describe(const std::vector<SchemaProblem>& problems) {
  std::string s;
  for (const auto& p : problems) s += "[" + p.path + "] " + p.message + "\n";
  return s;
}

TEST(Schema, NamesAreSortedAndIncludeTheJobSchemas) {
  const auto names = SchemaNames();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const char* n :
       {"job_spec", "job_common", "job_simulate", "job_sweep", "job_step_response",
        "job_terrain_suite", "job_record", "job_train", "job_study", "job_evolve"}) {
    EXPECT_TRUE(std::find(names.begin(), names.end(), n) != names.end()) << n;
  }
}

TEST(Schema, EmbeddedTextsAreTheFilesInTheSourceTree) {
  for (const auto& name : SchemaNames()) {
    std::ifstream in(std::string(HEXAPOD_SOURCE_DIR) + "/api/schemas/" + name + ".json");
    ASSERT_TRUE(in) << name;
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(SchemaText(name), text.str()) << name << ".json changed without a rebuild";
  }
}

TEST(Schema, EverySchemaCompilesWithItsReferences) {
  // A reference that does not resolve, or a keyword valijson rejects, throws std::logic_error
  // here; a document that merely does not match throws SchemaError.
  for (const auto& name : SchemaNames()) {
    EXPECT_NO_THROW({
      try {
        Validate(name, json::object());
      } catch (const SchemaError&) {
      }
    }) << name;
  }
}

TEST(Schema, EveryJobFieldIsDocumentedAndClosed) {
  // Every object schema of a job kind (and of its branches) lists its fields with a description
  // and allows no others.
  for (const auto& name : SchemaNames()) {
    if (!name.starts_with("job_") || name == "job_spec" || name == "job_common") continue;
    const json schema = json::parse(SchemaText(name));
    std::vector<json> objects{schema};
    if (schema.contains("definitions")) {
      for (const auto& [key, d] : schema["definitions"].items()) objects.push_back(d);
    }
    int closed = 0;
    for (const json& o : objects) {
      if (!o.contains("properties")) continue;
      EXPECT_EQ(o.value("additionalProperties", true), false) << name;
      closed += o.value("additionalProperties", true) ? 0 : 1;
      for (const auto& [field, p] : o["properties"].items()) {
        EXPECT_TRUE(p.contains("description")) << name << "." << field;
      }
    }
    EXPECT_GE(closed, 1) << name;
  }
}

TEST(Schema, UnknownSchemaIsOutOfRange) {
  EXPECT_THROW(Validate("no_such_schema", json::object()), std::out_of_range);
  EXPECT_THROW(SchemaText("no_such_schema"), std::out_of_range);
}

TEST(Schema, ValidJobSpecsPassThroughCrossFileReferences) {
  // job_spec.json → job_sweep.json → job_common.json#/definitions/grid_axis.
  EXPECT_TRUE(Problems("job_spec", {{"kind", "sweep"},
                                    {"kp", {{"start", 0.1}, {"stop", 10.2}, {"step", 0.1}}},
                                    {"ki", 2.5},
                                    {"kd", 0.1},
                                    {"seconds", 6},
                                    {"target_deg", 45}})
                  .empty());
  EXPECT_TRUE(Problems("job_spec", json::parse(R"({
    "kind": "simulate", "seconds": 2, "terrain": {"kind": "boxes", "height_m": 0.03, "seed": 4},
    "joints": [{"joint": "leg1.hip1", "controller": "pid",
                "gains": {"kp": 18, "ki": 27, "kd": 0.3}},
               {"joint": "leg2.*", "controller": "lcnn", "model": "m.json"}]})"))
                  .empty());
  EXPECT_TRUE(Problems("job_sweep", {{"kind", "sweep"}}).empty());
}

TEST(Schema, OutOfRangeValueIsReportedAtItsPointer) {
  const auto p =
      Problems("job_spec", {{"kind", "sweep"}, {"kp", {{"start", 1}, {"stop", 3}, {"step", 0}}}});
  EXPECT_TRUE(HasProblem(p, "/kp/step", "greater than 0")) << Describe(p);
  // Only the leaf problem: valijson's summaries of enclosing keywords are dropped.
  EXPECT_EQ(p.size(), 1u) << Describe(p);
}

TEST(Schema, LimitsAreShownAsWritten) {
  const auto p = Problems("job_spec", {{"kind", "sweep"}, {"seconds", 7200}});
  EXPECT_TRUE(HasProblem(p, "/seconds", "less than or equal to 3600")) << Describe(p);
  EXPECT_FALSE(HasProblem(p, "/seconds", "3600.0")) << Describe(p);
}

TEST(Schema, UnknownKeyIsNamed) {
  const auto p = Problems("job_spec", {{"kind", "sweep"}, {"kpp", 1}});
  EXPECT_TRUE(HasProblem(p, "", "'kpp'")) << Describe(p);
}

TEST(Schema, WrongTypeIsReported) {
  const auto p = Problems("job_spec", {{"kind", "simulate"}, {"seconds", "2"}});
  EXPECT_TRUE(HasProblem(p, "/seconds", "type")) << Describe(p);
}

TEST(Schema, ArrayIndicesArePartOfThePointer) {
  const auto p = Problems("job_spec", json::parse(R"({"kind": "simulate", "joints": [
      {"joint": "leg1.hip1", "controller": "pid", "gains": {"kp": 1, "ki": 2, "kd": 3}},
      {"joint": "leg9.hip1", "controller": "pid", "gains": {"kp": 1, "ki": 2, "kd": 3}}]})"));
  EXPECT_TRUE(HasProblem(p, "/joints/1/joint", "pattern")) << Describe(p);
  EXPECT_FALSE(std::any_of(p.begin(), p.end(),
                           [](const SchemaProblem& q) { return q.path == "/joints/0/joint"; }));
}

TEST(Schema, ConditionalRequirementsAreChecked) {
  // An lcnn controller needs its model; a pid one its gains, all three of them (gains.json).
  auto p = Problems("job_spec", json::parse(R"({"kind": "simulate", "joints": [
      {"joint": "leg1.hip1", "controller": "lcnn"}]})"));
  EXPECT_TRUE(HasProblem(p, "/joints/0", "'model'")) << Describe(p);
  p = Problems("job_spec", json::parse(R"({"kind": "record", "drive": [
      {"joint": "all", "controller": "pid"}]})"));
  EXPECT_TRUE(HasProblem(p, "/drive/0", "'gains'")) << Describe(p);
  p = Problems("job_spec", json::parse(R"({"kind": "record", "drive": [
      {"joint": "all", "controller": "pid", "gains": {"kp": 1}}]})"));
  EXPECT_TRUE(HasProblem(p, "/drive/0/gains", "'ki'")) << Describe(p);
  // A pid entry has no model, an lcnn one no gains.
  p = Problems("job_spec", json::parse(R"({"kind": "record", "drive": [
      {"joint": "all", "controller": "lcnn", "model": "m.json",
       "gains": {"kp": 1, "ki": 1, "kd": 1}}]})"));
  EXPECT_FALSE(p.empty());
}

TEST(Schema, MissingOrUnknownKind) {
  auto p = Problems("job_spec", {{"seconds", 2}});
  EXPECT_TRUE(HasProblem(p, "", "'kind'")) << Describe(p);
  EXPECT_EQ(p.size(), 1u) << Describe(p);
  p = Problems("job_spec", {{"kind", "dance"}});
  EXPECT_TRUE(HasProblem(p, "/kind", "enum")) << Describe(p);
  p = Problems("job_spec", json::array());
  EXPECT_TRUE(HasProblem(p, "", "type")) << Describe(p);
}

TEST(Schema, EveryProblemIsListed) {
  const auto p = Problems("job_spec", {{"kind", "step_response"}, {"kp", -1}, {"ki", "x"}});
  EXPECT_TRUE(HasProblem(p, "/kp", "greater than or equal to 0")) << Describe(p);
  EXPECT_TRUE(HasProblem(p, "/ki", "type")) << Describe(p);
}

TEST(Schema, ErrorMessageNamesSchemaAndPath) {
  try {
    Validate("job_spec", {{"kind", "sweep"}, {"kd", -1}});
    FAIL() << "expected a SchemaError";
  } catch (const SchemaError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("job_spec"), std::string::npos) << what;
    EXPECT_NE(what.find("/kd"), std::string::npos) << what;
    // A SchemaError is a CodecError is an invalid_argument: every boundary maps it to bad input.
    const std::invalid_argument& base = e;
    EXPECT_STREQ(base.what(), e.what());
  }
}

TEST(Schema, ValidatesFromSeveralThreadsAtOnce) {
  std::vector<std::thread> threads;
  std::vector<int> wrong(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        const bool good = (i + t) % 2 == 0;
        const json doc = {{"kind", "step_response"}, {"kp", good ? 1.0 : -1.0}};
        if (Problems(t % 2 == 0 ? "job_spec" : "job_step_response", doc).empty() != good) {
          ++wrong[t];
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong, std::vector<int>(4, 0));
}

}  // namespace
}  // namespace hexapod::api
