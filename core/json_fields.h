// Strict JSON configs: an Options struct reads its fields one by one from a JSON object, and any
// key that no field asked for is an error that names the key and the file.
#pragma once

#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace codedvo {

class JsonFields {
 public:
  // object must be a JSON object; context names its source (a file, or "file: section").
  JsonFields(const nlohmann::json& object, std::string context);

  // Reads key into *value if present; leaves *value unchanged otherwise. Throws naming the key
  // if the value has the wrong type.
  template <typename T>
  void Get(const std::string& key, T* value) {
    seen_.insert(key);
    auto it = object_.find(key);
    if (it == object_.end()) return;
    try {
      *value = it->template get<T>();
    } catch (const nlohmann::json::exception& e) {
      throw Error(context_ + ": key '" + key + "' has the wrong type (" + e.what() + ")");
    }
  }

  // True if the object has key; marks the key as known.
  bool Has(const std::string& key);

  // The sub-object under key (marked as known), or an empty object if absent.
  nlohmann::json Object(const std::string& key);

  // Throws naming the first key that no Get/Has/Object call asked for.
  void Finish() const;

  const std::string& context() const { return context_; }

 private:
  const nlohmann::json& object_;
  std::string context_;
  std::set<std::string> seen_;
};

// The deepest nesting of objects and arrays any JSON the project reads may have. Deeper input
// would overflow the stack in nlohmann's recursive copy and dump (and tinygltf's conversion).
inline constexpr int kMaxJsonDepth = 64;

// Throws "<source>: JSON nested deeper than 64 levels" if text opens more than kMaxJsonDepth
// objects/arrays at once (brackets inside strings do not count). Scans without parsing, so it
// can guard third-party parsers (tinygltf); text need not be valid JSON.
void CheckJsonDepth(const std::string& text, const std::string& source);

// Parses JSON text read from source (a file, or "file: attribute X"); throws naming source for
// nesting deeper than kMaxJsonDepth or a parse error. Every JSON the project reads goes through
// it or ReadJsonFile.
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);

// Reads and parses a JSON file (ParseJsonText); throws naming the file.
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace codedvo
