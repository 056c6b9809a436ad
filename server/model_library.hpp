#pragma once
// Trained and evolved LCNN models the server keeps: files under DATA/models, rows in the store,
// parsed models cached for sessions. Who sees what: everyone sees their own models and every
// teacher's (a teacher can hand a model to the class); only the owner or a teacher deletes.
//
// Threads: any thread; the cache is under mutex_.

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "server/auth.hpp"
#include "server/store.hpp"
#include "sim/learn/lcnn.hpp"

namespace hexapod::server {

class ModelLibrary {
 public:
  ModelLibrary(Store& store, const Auth& auth) : store_(store), auth_(auth) {}

  /// Validates a model document (api::LcnnModelFromJson), writes it and records it. Throws
  /// ApiError 400 naming the problem for an invalid model; nothing is stored then.
  ModelRow Add(const std::string& owner, const nlohmann::json& document, const std::string& source,
               std::string name = "");
  /// The same for a model file a job wrote.
  ModelRow AddFile(const std::string& owner, const std::filesystem::path& file,
                   const std::string& source, std::string name = "");

  /// Throws ApiError 404 for an unknown model or one the caller may not see.
  ModelRow Get(const Identity& who, const std::string& id);
  std::vector<ModelRow> List(const Identity& who);
  /// Models a job registered ("job:ID" sources).
  std::vector<ModelRow> FromSource(const std::string& source);
  void Delete(const Identity& who, const std::string& id);
  /// The parsed model, cached; throws ApiError 404 as Get().
  std::shared_ptr<const LcnnModel> Load(const Identity& who, const std::string& id);
  std::filesystem::path File(const ModelRow& row) const { return store_.ModelFile(row.id); }

 private:
  bool Visible(const Identity& who, const ModelRow& row);

  Store& store_;
  const Auth& auth_;
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const LcnnModel>> cache_;
};

/// nlohmann form of a model row (the API's Model document).
nlohmann::json ToJson(const ModelRow& row);

}  // namespace hexapod::server
