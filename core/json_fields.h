// Strict JSON configs: an Options struct reads its fields one by one from a JSON object, and any
// key that no field asked for is an error that names the key and the file.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace codedvo {

// Throws Error("<value> is not an integer in [min, max]") unless value, if it is a number, is a
// whole number within [min, max]. Values of other types pass (get<T> rejects them).
void CheckJsonInteger(const nlohmann::json& value, int64_t min, uint64_t max);

namespace json_internal {
template <typename T>
struct ElementOf {
  using type = void;
};
template <typename E>
struct ElementOf<std::vector<E>> {
  using type = E;
};
template <typename E, size_t N>
struct ElementOf<std::array<E, N>> {
  using type = E;
};
template <typename T>
inline constexpr bool kIsInteger = std::is_integral_v<T> && !std::is_same_v<T, bool>;
template <typename T>
void CheckInteger(const nlohmann::json& value) {
  CheckJsonInteger(value, static_cast<int64_t>(std::numeric_limits<T>::min()),
                   static_cast<uint64_t>(std::numeric_limits<T>::max()));
}
}  // namespace json_internal

// value.get<T>(), except that a number read into an integer (or a list of integers) must be a
// whole number within T's range: nlohmann converts 1e30 to an integer with undefined behaviour,
// and -1 to uint64_t as 2^64 - 1. Throws Error for such a number, nlohmann's exception for a
// value of the wrong type.
template <typename T>
T JsonAs(const nlohmann::json& value) {
  using Element = typename json_internal::ElementOf<T>::type;
  if constexpr (json_internal::kIsInteger<T>) {
    json_internal::CheckInteger<T>(value);
  } else if constexpr (json_internal::kIsInteger<Element>) {
    if (value.is_array())
      for (const nlohmann::json& item : value)
        json_internal::CheckInteger<Element>(item);
  }
  return value.template get<T>();
}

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
      *value = JsonAs<T>(*it);
    } catch (const nlohmann::json::exception& e) {
      throw Error(context_ + ": key '" + key + "' has the wrong type (" + e.what() + ")");
    } catch (const Error& e) {
      throw Error(context_ + ": key '" + key + "': " + e.what());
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
