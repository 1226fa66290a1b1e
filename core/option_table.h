// Options bound once. Each options struct has one OptionTable: per field its JSON key (SI
// units, a dotted path for nested objects: "noise.sigma"), a one-line help text, and the name
// and unit scale of its CLI flag. The table drives the struct's strict JSON reading (an unknown
// key is an error naming it), its JSON writing, its flags (apps/option_flags.h binds them) and
// the defaults the flags document (read from a default-constructed struct). In the spirit of
// COLMAP's OptionManager: one line per option instead of a field, a JSON read, a JSON write, a
// flag, its storage and its application.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/enum_names.h"
#include "core/json_fields.h"

namespace codedvo {

// How a field appears at the CLI.
struct FlagSpec {
  std::string name;    // Flag name without "--"; empty: the key's last part with '_' as '-'.
  double scale = 1.0;  // Numbers: field value = flag value x scale (1e-3: a mm flag, m field).
};

// The JSON type of a field, which the CLI binder parses flag text into.
enum class OptionKind {
  kNumber,
  kInteger,
  kBool,
  kString,
  kNumberList,
  kIntegerList,
  kStringList,
  kChoice
};

template <typename Options>
class OptionTable {
 public:
  struct Field {
    std::string key;   // JSON key path, e.g. "focal_length_m", "noise.sigma".
    std::string help;  // One line, with the unit.
    FlagSpec flag;     // CLI flag.
    OptionKind kind = OptionKind::kNumber;
    size_t list_size = 0;              // Fixed-size lists (std::array); 0: any length.
    std::vector<std::string> choices;  // kChoice: the allowed names.
    std::function<void(const nlohmann::json&, Options*)> set;  // Throws nlohmann errors.
    std::function<nlohmann::json(const Options&)> get;

    // The flag's name without "--".
    std::string FlagName() const;
    // The field's value in defaults as the flag documents it: in the flag's unit, a list as
    // its items separated by spaces ("none" if empty), "" for an empty string.
    std::string FlagDefault(const Options& defaults) const;
  };

  // A field of Options (double, int, uint64_t, bool, std::string, a vector / array of double or
  // int, or a vector of std::string).
  template <typename T>
  OptionTable& Add(std::string key, T Options::*member, std::string help, FlagSpec flag = {}) {
    return AddAt<T>(
        std::move(key), [member](Options& o) -> T& { return o.*member; }, std::move(help),
        std::move(flag));
  }

  // A field reached through access (e.g. a member of a nested struct).
  template <typename T, typename Access>
  OptionTable& AddAt(std::string key, Access access, std::string help, FlagSpec flag = {}) {
    Field field = Base(std::move(key), std::move(help), std::move(flag));
    field.kind = KindOf<T>(&field.list_size);
    field.set = [access](const nlohmann::json& value, Options* o) {
      access(*o) = JsonAs<T>(value);
    };
    field.get = [access](const Options& o) {
      Options copy = o;
      return nlohmann::json(access(copy));
    };
    fields_.push_back(std::move(field));
    return *this;
  }

  // An enum field stored by name: parse(name) -> E (throws codedvo::Error for a bad name),
  // name(E) -> name, choices: every name.
  template <typename E, typename Access>
  OptionTable& AddChoice(std::string key, Access access, std::function<E(const std::string&)> parse,
                         std::function<std::string(E)> name, std::vector<std::string> choices,
                         std::string help, FlagSpec flag = {}) {
    Field field = Base(std::move(key), std::move(help), std::move(flag));
    field.kind = OptionKind::kChoice;
    field.choices = std::move(choices);
    field.set = [access, parse](const nlohmann::json& value, Options* o) {
      access(*o) = parse(value.get<std::string>());
    };
    field.get = [access, name](const Options& o) {
      Options copy = o;
      return nlohmann::json(name(access(copy)));
    };
    fields_.push_back(std::move(field));
    return *this;
  }

  // An enum field named by its table (core/enum_names.h); the key names it in parse errors.
  template <typename E, size_t N, typename Access>
  OptionTable& AddEnum(std::string key, Access access, const EnumEntry<E> (&names)[N],
                       std::string help, FlagSpec flag = {}) {
    const EnumEntry<E>(*table)[N] = &names;
    const std::string what = key;
    return AddChoice<E>(
        std::move(key), access,
        [table, what](const std::string& text) { return ParseEnum(*table, text, what); },
        [table](E value) { return EnumName(*table, value); }, EnumNames(names), std::move(help),
        std::move(flag));
  }

  // Every field of inner, reached through access (Options -> Inner&), with prefix in front of
  // its key: one binding of a nested options struct serves every struct that holds it.
  template <typename Inner, typename Access>
  OptionTable& Include(const OptionTable<Inner>& inner, Access access,
                       const std::string& prefix = "") {
    for (const auto& in : inner.fields()) {
      Field field = Base(prefix + in.key, in.help, in.flag);
      field.kind = in.kind;
      field.list_size = in.list_size;
      field.choices = in.choices;
      field.set = [access, set = in.set](const nlohmann::json& value, Options* o) {
        set(value, &access(*o));
      };
      field.get = [access, get = in.get](const Options& o) {
        Options copy = o;
        return get(access(copy));
      };
      fields_.push_back(std::move(field));
    }
    return *this;
  }

  const std::vector<Field>& fields() const { return fields_; }

  // Every field, nested by key path.
  nlohmann::json ToJson(const Options& options) const;

  // Sets the fields object holds on *options (others keep their values). Throws codedvo::Error
  // "<context>: unknown key 'k'" for a key no field has, "<context>: key 'k' has the wrong type
  // (...)" or "<context>: <the parse error>" for a bad value.
  void ReadJson(const nlohmann::json& object, const std::string& context, Options* options) const;

 private:
  static Field Base(std::string key, std::string help, FlagSpec flag) {
    Field field;
    field.key = std::move(key);
    field.help = std::move(help);
    field.flag = std::move(flag);
    return field;
  }

  template <typename T>
  static OptionKind KindOf(size_t* list_size);

  std::vector<Field> fields_;
};

// Type-independent parts, in option_table.cc.
namespace option_table_internal {
// object's value at the dotted path, or nullptr.
const nlohmann::json* Find(const nlohmann::json& object, const std::string& path);
// Sets the value at the dotted path, creating objects on the way.
void Put(nlohmann::json* object, const std::string& path, nlohmann::json value);
// Throws "<context>: unknown key 'path'" for the first key of object (recursively, as a dotted
// path) that is neither in keys nor a prefix of one.
void RejectUnknownKeys(const nlohmann::json& object, const std::vector<std::string>& keys,
                       const std::string& context);
// The key's last part with '_' replaced by '-'.
std::string DefaultFlagName(const std::string& key);
// value as a flag documents it (numbers divided by scale, lists space-separated, "none" if
// empty).
std::string FlagText(const nlohmann::json& value, double scale);
// Rethrows the exception in flight as codedvo::Error naming context and key.
[[noreturn]] void RethrowForKey(const std::string& context, const std::string& key);
}  // namespace option_table_internal

template <typename Options>
std::string OptionTable<Options>::Field::FlagName() const {
  return flag.name.empty() ? option_table_internal::DefaultFlagName(key) : flag.name;
}

template <typename Options>
std::string OptionTable<Options>::Field::FlagDefault(const Options& defaults) const {
  return option_table_internal::FlagText(get(defaults), flag.scale);
}

template <typename Options>
template <typename T>
OptionKind OptionTable<Options>::KindOf(size_t* list_size) {
  *list_size = 0;
  if constexpr (std::is_same_v<T, bool>) {
    return OptionKind::kBool;
  } else if constexpr (std::is_floating_point_v<T>) {
    return OptionKind::kNumber;
  } else if constexpr (std::is_integral_v<T>) {
    return OptionKind::kInteger;
  } else if constexpr (std::is_same_v<T, std::string>) {
    return OptionKind::kString;
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    return OptionKind::kNumberList;
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    return OptionKind::kIntegerList;
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    return OptionKind::kStringList;
  } else {
    *list_size = std::tuple_size<T>::value;
    return std::is_floating_point_v<typename T::value_type> ? OptionKind::kNumberList
                                                            : OptionKind::kIntegerList;
  }
}

template <typename Options>
nlohmann::json OptionTable<Options>::ToJson(const Options& options) const {
  nlohmann::json json = nlohmann::json::object();
  for (const Field& field : fields_)
    option_table_internal::Put(&json, field.key, field.get(options));
  return json;
}

template <typename Options>
void OptionTable<Options>::ReadJson(const nlohmann::json& object, const std::string& context,
                                    Options* options) const {
  std::vector<std::string> keys;
  for (const Field& field : fields_)
    keys.push_back(field.key);
  option_table_internal::RejectUnknownKeys(object, keys, context);
  for (const Field& field : fields_) {
    const nlohmann::json* value = option_table_internal::Find(object, field.key);
    if (!value) continue;
    try {
      field.set(*value, options);
    } catch (...) {
      option_table_internal::RethrowForKey(context, field.key);
    }
  }
}

}  // namespace codedvo
