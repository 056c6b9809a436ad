#include "server/model_library.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "api/lcnn_codec.hpp"
#include "server/http_util.hpp"

namespace hexapod::server {

using nlohmann::json;

namespace {

std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &n, EVP_sha256(), nullptr);
  std::string hex;
  char buf[3];
  for (unsigned int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", digest[i]);
    hex += buf;
  }
  return hex;
}

}  // namespace

json ToJson(const ModelRow& r) {
  return {{"id", r.id},         {"name", r.name},
          {"owner", r.owner},   {"joint", r.joint},
          {"inputs", r.inputs}, {"clusters", r.clusters},
          {"source", r.source}, {"sha256", r.sha256},
          {"bytes", r.bytes},   {"created_at", FormatTime(r.created_ms)}};
}

ModelRow ModelLibrary::Add(const std::string& owner, const json& document,
                           const std::string& source, std::string name) {
  LcnnModel model;
  try {
    model = api::LcnnModelFromJson(document);
  } catch (const std::invalid_argument& e) {
    throw Invalid(std::string("not a valid LCNN model: ") + e.what());
  }
  if (model.net.shape().inputs != 6 && model.net.shape().inputs != 9) {
    throw Invalid("not a usable LCNN model: it has " + std::to_string(model.net.shape().inputs) +
                      " inputs; a joint controller takes 6 or 9",
                  "/network/inputs");
  }
  ModelRow row;
  row.id = Store::NewId();
  row.owner = owner;
  row.joint = model.joint;
  row.inputs = model.net.shape().inputs;
  row.clusters = model.net.shape().clusters;
  row.name = name.empty() ? model.joint + " (" + std::to_string(row.clusters) + " clusters)" : name;
  row.source = source;
  const std::string text = document.dump(1);
  row.sha256 = Sha256Hex(text);
  row.bytes = static_cast<std::int64_t>(text.size());
  row.created_ms = NowMs();
  // File first (atomically), then the row: a crash in between leaves an orphan file, never a
  // row without its file.
  const auto file = store_.ModelFile(row.id);
  const auto partial = file.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + partial);
  }
  std::filesystem::rename(partial, file);
  store_.InsertModel(row);
  std::lock_guard lock(mutex_);
  cache_[row.id] = std::make_shared<const LcnnModel>(std::move(model));
  return row;
}

ModelRow ModelLibrary::AddFile(const std::string& owner, const std::filesystem::path& file,
                               const std::string& source, std::string name) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  json document = json::parse(text.str(), nullptr, false);
  if (document.is_discarded()) {
    throw std::runtime_error("the job wrote a model that is not JSON: " + file.filename().string());
  }
  return Add(owner, document, source, std::move(name));
}

bool ModelLibrary::Visible(const Identity& who, const ModelRow& row) {
  // Teachers' models are the class's shared library.
  return who.Owns(row.owner) || auth_.IsTeacher(row.owner);
}

ModelRow ModelLibrary::Get(const Identity& who, const std::string& id) {
  auto row = store_.Model(id);
  if (!row || !Visible(who, *row)) throw NotFound("model " + id);
  return *row;
}

std::vector<ModelRow> ModelLibrary::List(const Identity& who) {
  std::vector<ModelRow> out;
  for (auto& r : store_.Models()) {
    if (Visible(who, r)) out.push_back(std::move(r));
  }
  std::reverse(out.begin(), out.end());  // newest first
  return out;
}

std::vector<ModelRow> ModelLibrary::FromSource(const std::string& source) {
  std::vector<ModelRow> out;
  for (auto& r : store_.Models()) {
    if (r.source == source) out.push_back(std::move(r));
  }
  return out;
}

void ModelLibrary::Delete(const Identity& who, const std::string& id) {
  const ModelRow row = Get(who, id);
  if (!who.Owns(row.owner)) {
    throw ApiError(http::status::forbidden, "forbidden",
                   "only its owner or a teacher may delete "
                   "model " +
                       id);
  }
  store_.DeleteModel(id);
  std::error_code ec;
  std::filesystem::remove(store_.ModelFile(id), ec);
  std::lock_guard lock(mutex_);
  cache_.erase(id);
}

std::shared_ptr<const LcnnModel> ModelLibrary::Load(const Identity& who, const std::string& id) {
  const ModelRow row = Get(who, id);
  {
    std::lock_guard lock(mutex_);
    if (auto it = cache_.find(id); it != cache_.end()) return it->second;
  }
  auto model = std::make_shared<const LcnnModel>(api::LoadLcnnModel(store_.ModelFile(row.id)));
  std::lock_guard lock(mutex_);
  cache_[id] = model;
  return model;
}

}  // namespace hexapod::server
