#include "core/json_fields.h"

#include "core/atomic_file.h"

namespace codedvo {

JsonFields::JsonFields(const nlohmann::json& object, std::string context)
    : object_(object), context_(std::move(context)) {
  if (!object_.is_object()) throw Error(context_ + ": expected a JSON object");
}

bool JsonFields::Has(const std::string& key) {
  seen_.insert(key);
  return object_.contains(key);
}

nlohmann::json JsonFields::Object(const std::string& key) {
  seen_.insert(key);
  auto it = object_.find(key);
  if (it == object_.end()) return nlohmann::json::object();
  if (!it->is_object()) throw Error(context_ + ": key '" + key + "' must be an object");
  return *it;
}

void JsonFields::Finish() const {
  for (const auto& item : object_.items()) {
    if (!seen_.count(item.key())) throw Error(context_ + ": unknown key '" + item.key() + "'");
  }
}

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadTextFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e400.
    throw Error(path + ": invalid JSON: " + e.what());
  }
}

}  // namespace codedvo
