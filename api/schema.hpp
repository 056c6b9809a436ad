#pragma once
// JSON Schema validation of request bodies and job specs against the schemas in api/schemas/
// (JSON Schema draft 7, also referenced from api/openapi.yaml). The schema files are embedded in
// the binary at build time, so the server and the CLI need no schema files at run time.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "api/json_codec.hpp"

namespace hexapod::api {

/// One violation: where in the document (JSON pointer, "" for the root) and what is wrong.
struct SchemaProblem {
  std::string path;
  std::string message;
};

/// A document that does not match its schema. what() names the first problem; problems() lists
/// all of them (the API returns them as the error's details).
class SchemaError : public CodecError {
 public:
  SchemaError(std::string schema, std::vector<SchemaProblem> problems);
  const std::string& schema() const { return schema_; }
  const std::vector<SchemaProblem>& problems() const { return problems_; }

 private:
  std::string schema_;
  std::vector<SchemaProblem> problems_;
};

/// Validates `document` against the embedded schema `name` (the file api/schemas/NAME.json, e.g.
/// "session_config", "job_spec"). Throws SchemaError listing every problem; throws
/// std::out_of_range for an unknown schema name (a programming error). Thread-safe.
void Validate(std::string_view name, const nlohmann::json& document);

/// The names of every embedded schema, sorted.
std::vector<std::string> SchemaNames();

/// The text of an embedded schema (for serving it and for tests); throws std::out_of_range.
std::string_view SchemaText(std::string_view name);

}  // namespace hexapod::api
