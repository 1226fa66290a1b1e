#include "core/json_fields.h"

#include <cmath>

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
    if (!seen_.count(item.key()))
      throw Error(context_ + ": unknown key '" + PrintableText(item.key()) + "'");
  }
}

void CheckJsonDepth(const std::string& text, const std::string& source) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxJsonDepth)
        throw Error(source + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                    " levels");
    } else if ((c == '}' || c == ']') && depth > 0) {
      --depth;
    }
  }
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& source) {
  CheckJsonDepth(text, source);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": invalid JSON: " + e.what());
  }
}

nlohmann::json ReadJsonFile(const std::string& path) {
  return ParseJsonText(ReadTextFile(path), path);
}

void CheckJsonInteger(const nlohmann::json& value, int64_t min, uint64_t max) {
  bool fits = true;
  if (value.is_number_unsigned()) {
    fits = value.get<uint64_t>() <= max;
  } else if (value.is_number_integer()) {
    const int64_t v = value.get<int64_t>();
    fits = v >= min && (v < 0 || static_cast<uint64_t>(v) <= max);
  } else if (value.is_number_float()) {
    // 2^64 as a double: max + 1.0 would round to it for uint64_t, so compare with < on it.
    const double v = value.get<double>(), top = static_cast<double>(max);
    fits = std::isfinite(v) && v == std::floor(v) && v >= static_cast<double>(min) &&
           (v < top || (v == top && max < (uint64_t{1} << 53)));
  }
  if (!fits)
    throw Error(value.dump() + " is not an integer in [" + std::to_string(min) + ", " +
                std::to_string(max) + "]");
}

}  // namespace codedvo
