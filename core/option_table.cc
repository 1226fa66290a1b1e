#include "core/option_table.h"

#include <sstream>

#include "core/error.h"

namespace codedvo::option_table_internal {
namespace {

bool IsPrefix(const std::string& prefix, const std::string& key) {
  return key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0 &&
         key[prefix.size()] == '.';
}

void Reject(const nlohmann::json& object, const std::string& path,
            const std::vector<std::string>& keys, const std::string& context) {
  if (!object.is_object()) throw Error(context + ": expected a JSON object");
  for (const auto& item : object.items()) {
    const std::string key = path.empty() ? item.key() : path + "." + item.key();
    bool field = false, prefix = false;
    for (const std::string& k : keys) {
      field = field || k == key;
      prefix = prefix || IsPrefix(key, k);
    }
    if (field) continue;
    if (!prefix) throw Error(context + ": unknown key '" + PrintableText(key) + "'");
    if (!item.value().is_object())
      throw Error(context + ": key '" + PrintableText(key) + "' must be an object");
    Reject(item.value(), key, keys, context);
  }
}

}  // namespace

const nlohmann::json* Find(const nlohmann::json& object, const std::string& path) {
  const nlohmann::json* node = &object;
  size_t start = 0;
  while (true) {
    const size_t dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!node->is_object()) return nullptr;
    const auto it = node->find(part);
    if (it == node->end()) return nullptr;
    node = &*it;
    if (dot == std::string::npos) return node;
    start = dot + 1;
  }
}

void Put(nlohmann::json* object, const std::string& path, nlohmann::json value) {
  nlohmann::json* node = object;
  size_t start = 0;
  for (size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', start)) {
    node = &(*node)[path.substr(start, dot - start)];
    start = dot + 1;
  }
  (*node)[path.substr(start)] = std::move(value);
}

void RejectUnknownKeys(const nlohmann::json& object, const std::vector<std::string>& keys,
                       const std::string& context) {
  Reject(object, "", keys, context);
}

std::string DefaultFlagName(const std::string& key) {
  std::string name = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  for (char& c : name)
    if (c == '_') c = '-';
  return name;
}

std::string FlagText(const nlohmann::json& value, double scale) {
  std::ostringstream text;
  auto put = [&](const nlohmann::json& v) {
    if (v.is_number_float()) {
      text << v.get<double>() / scale;
    } else if (v.is_string()) {
      text << v.get<std::string>();
    } else {
      text << v.dump();
    }
  };
  if (!value.is_array()) {
    put(value);
    return text.str();
  }
  if (value.empty()) return "none";
  for (size_t i = 0; i < value.size(); ++i) {
    if (i) text << ' ';
    put(value[i]);
  }
  return text.str();
}

void RethrowForKey(const std::string& context, const std::string& key) {
  try {
    throw;
  } catch (const nlohmann::json::exception& e) {
    throw Error(context + ": key '" + key + "' has the wrong type (" + e.what() + ")");
  } catch (const Error& e) {
    throw Error(context + ": key '" + key + "': " + e.what());
  }
}

}  // namespace codedvo::option_table_internal
