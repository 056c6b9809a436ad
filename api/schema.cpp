#include "api/schema.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <stdexcept>
#include <utility>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

namespace hexapod::api {

namespace internal {
// Generated at build time by api/embed_schemas.cmake: (name, text) of every api/schemas/*.json.
const std::vector<std::pair<std::string_view, std::string_view>>& EmbeddedSchemaFiles();
}  // namespace internal

namespace {

// Every schema file is addressed by an absolute URI of this form. valijson's own URI handling is a
// placeholder (a relative reference is concatenated to the scope, and pointers inside documents
// without an id share one cache key), so before parsing, every "$ref" is rewritten to an absolute
// URI and every "$id" is dropped: then each reference names its document and pointer exactly.
constexpr std::string_view kUriPrefix = "hexapod-schema://";

const std::map<std::string, std::string_view, std::less<>>& Texts() {
  static const auto* texts = [] {
    auto* m = new std::map<std::string, std::string_view, std::less<>>;
    for (const auto& [name, text] : internal::EmbeddedSchemaFiles()) m->emplace(name, text);
    return m;
  }();
  return *texts;
}

std::string_view TextOrThrow(std::string_view name) {
  const auto& texts = Texts();
  const auto it = texts.find(name);
  if (it == texts.end()) throw std::out_of_range("no schema named '" + std::string(name) + "'");
  return it->second;
}

// "terrain.json", "./terrain.json#/definitions/x" or "#/definitions/x" (inside `self`) →
// "hexapod-schema://terrain.json#/definitions/x".
std::string AbsoluteRef(const std::string& ref, std::string_view self) {
  const std::size_t hash = ref.find('#');
  std::string document = ref.substr(0, hash);
  const std::string fragment = hash == std::string::npos ? "" : ref.substr(hash);
  if (document.find("://") != std::string::npos) return ref;  // already absolute
  if (document.empty()) document = std::string(self) + ".json";
  while (document.starts_with("./")) document.erase(0, 2);
  return std::string(kUriPrefix) + document + fragment;
}

void MakeRefsAbsolute(nlohmann::json& node, std::string_view self) {
  if (node.is_array()) {
    for (auto& item : node) MakeRefsAbsolute(item, self);
    return;
  }
  if (!node.is_object()) return;
  if (auto id = node.find("$id"); id != node.end() && id->is_string()) node.erase(id);
  for (auto& [key, value] : node.items()) {
    if (key == "$ref" && value.is_string()) {
      value = AbsoluteRef(value.get<std::string>(), self);
    } else {
      MakeRefsAbsolute(value, self);
    }
  }
}

// The parsed, reference-rewritten document of schema `name`.
nlohmann::json Document(std::string_view name) {
  nlohmann::json document = nlohmann::json::parse(TextOrThrow(name));
  MakeRefsAbsolute(document, name);
  return document;
}

// valijson's document fetcher: "hexapod-schema://NAME.json" → a new copy of that document.
const nlohmann::json* FetchDocument(const std::string& uri) {
  std::string_view rest(uri);
  if (!rest.starts_with(kUriPrefix)) return nullptr;
  rest.remove_prefix(kUriPrefix.size());
  if (!rest.ends_with(".json")) return nullptr;
  rest.remove_suffix(5);
  if (!Texts().contains(rest)) return nullptr;
  return new nlohmann::json(Document(rest));
}

void FreeDocument(const nlohmann::json* document) { delete document; }

// Compiled schemas, built on first use and kept for the life of the process. valijson's
// validation only reads a Schema, so one compiled schema serves every thread.
class SchemaCache {
 public:
  const valijson::Schema& Get(std::string_view name) {
    std::lock_guard lock(mutex_);
    auto it = compiled_.find(name);
    if (it == compiled_.end()) {
      it = compiled_.emplace(std::string(name), Compile(name)).first;
    }
    return *it->second;
  }

 private:
  static std::unique_ptr<valijson::Schema> Compile(std::string_view name) {
    const nlohmann::json document = Document(name);
    auto schema = std::make_unique<valijson::Schema>();
    valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
    const valijson::adapters::NlohmannJsonAdapter adapter(document);
    try {
      parser.populateSchema(adapter, *schema, FetchDocument, FreeDocument);
    } catch (const std::exception& e) {
      // A broken schema is a build defect, not bad input.
      throw std::logic_error("schema " + std::string(name) + ".json: " + e.what());
    }
    return schema;
  }

  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<valijson::Schema>, std::less<>> compiled_;
};

SchemaCache& Cache() {
  static auto* cache = new SchemaCache;
  return *cache;
}

// valijson's context {"<root>", "[kp]", "[0]"} → the JSON pointer "/kp/0".
std::string JsonPointer(const std::vector<std::string>& context) {
  std::string pointer;
  for (const std::string& part : context) {
    if (part == "<root>") continue;
    std::string token = part;
    if (token.size() >= 2 && token.front() == '[' && token.back() == ']') {
      token = token.substr(1, token.size() - 2);
    }
    // RFC 6901 escapes.
    std::string escaped;
    for (char c : token) {
      if (c == '~') {
        escaped += "~0";
      } else if (c == '/') {
        escaped += "~1";
      } else {
        escaped += c;
      }
    }
    pointer += "/" + escaped;
  }
  return pointer;
}

// valijson prints limits with std::to_string ("10.000000"); show them as written ("10").
std::string TidyNumbers(const std::string& message) {
  static const std::regex decimal(R"(\d+\.\d+)");
  std::string tidy;
  std::size_t copied = 0;
  for (auto it = std::sregex_iterator(message.begin(), message.end(), decimal);
       it != std::sregex_iterator(); ++it) {
    std::string number = it->str();
    number.erase(number.find_last_not_of('0') + 1);
    if (number.back() == '.') number.pop_back();
    tidy += message.substr(copied, static_cast<std::size_t>(it->position()) - copied) + number;
    copied = static_cast<std::size_t>(it->position() + it->length());
  }
  return tidy + message.substr(copied);
}

// valijson follows every leaf error with one summary per enclosing keyword ("Failed to validate
// against schema associated with property name 'kp'", "... child schema #2", "... conditional
// schema ..."). The leaves say it all; the summaries are dropped unless nothing else is left.
bool IsSummary(const std::string& message) {
  static constexpr std::string_view kSummaries[] = {
      "Failed to validate against schema associated with property name",
      "Failed to validate against child schema #",
      "Failed to validate against a conditional schema",
      "Failed to validate item #",
      "Failed to validate against additional properties schema",
      "Failed to validate against any child schemas allowed by oneOf",
      "Failed to validate against any schemas allowed by anyOf",
  };
  return std::any_of(std::begin(kSummaries), std::end(kSummaries),
                     [&](std::string_view s) { return message.starts_with(s); });
}

// valijson's wording, made shorter where it is long-winded, with what was found where it helps.
std::string Reword(const std::string& message, const std::string& pointer,
                   const nlohmann::json& document) {
  static const std::string kUnknown =
      "Object contains a property that could not be validated using 'properties' or "
      "'additionalProperties' constraints: ";
  if (message.starts_with(kUnknown)) {
    std::string name = message.substr(kUnknown.size());
    if (name.ends_with('.')) name.pop_back();
    return "unknown property " + name;
  }
  if (message.starts_with("Value type not permitted by 'type' constraint")) {
    std::string found = "?";
    try {
      found = document.at(nlohmann::json::json_pointer(pointer)).type_name();
    } catch (const std::exception&) {
      // A pointer valijson made that nlohmann does not follow: say less.
    }
    return "wrong type (got " + found + ")";
  }
  return message;
}

}  // namespace

SchemaError::SchemaError(std::string schema, std::vector<SchemaProblem> problems)
    : CodecError([&] {
        std::string what = schema;
        if (!problems.empty()) {
          const SchemaProblem& first = problems.front();
          what += ": " + (first.path.empty() ? std::string("(document)") : first.path) + ": " +
                  first.message;
        }
        return what;
      }()),
      schema_(std::move(schema)),
      problems_(std::move(problems)) {}

void Validate(std::string_view name, const nlohmann::json& document) {
  const valijson::Schema& schema = Cache().Get(name);
  valijson::Validator validator(valijson::Validator::kStrongTypes);
  valijson::ValidationResults results;
  const valijson::adapters::NlohmannJsonAdapter target(document);
  if (validator.validate(schema, target, &results)) return;

  std::vector<SchemaProblem> all;
  valijson::ValidationResults::Error error;
  while (results.popError(error)) {
    std::string pointer = JsonPointer(error.context);
    std::string message = Reword(TidyNumbers(error.description), pointer, document);
    all.push_back({std::move(pointer), std::move(message)});
  }
  std::vector<SchemaProblem> leaves;
  for (const SchemaProblem& p : all) {
    if (IsSummary(p.message)) continue;
    const bool duplicate = std::any_of(leaves.begin(), leaves.end(), [&](const SchemaProblem& q) {
      return q.path == p.path && q.message == p.message;
    });
    if (!duplicate) leaves.push_back(p);
  }
  throw SchemaError(std::string(name), leaves.empty() ? all : leaves);
}

std::vector<std::string> SchemaNames() {
  std::vector<std::string> names;
  for (const auto& [name, text] : Texts()) names.push_back(name);
  return names;  // a std::map is already sorted
}

std::string_view SchemaText(std::string_view name) { return TextOrThrow(name); }

}  // namespace hexapod::api
