// CLI flags from an OptionTable (core/option_table.h): one flag per field, with the field's
// help, its allowed values and its default (from a default-constructed Options, in the flag's
// unit; a bool field is a flag that sets it, without a default). Values given on the command line
// are applied on top of whatever the options hold already, so the precedence is defaults < config
// file < flags.
#pragma once

#include <CLI/CLI.hpp>

#include <deque>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "apps/flag_checks.h"
#include "apps/flag_names.h"
#include "core/error.h"
#include "core/option_table.h"

namespace codedvo::apps {

template <typename Options>
class OptionFlags {
 public:
  using Field = typename OptionTable<Options>::Field;

  // Adds a flag to command for every field of table whose key is not in skip. Keep the object
  // alive until the command has run: the flags write into it.
  OptionFlags(CLI::App* command, OptionTable<Options> table, const std::set<std::string>& skip = {})
      : table_(std::move(table)) {
    const Options defaults;
    for (const Field& field : table_.fields()) {
      if (skip.count(field.key)) continue;
      bound_.push_back({&field, nullptr, {}});
      Bound& b = bound_.back();
      b.option = Register(command, field, field.FlagDefault(defaults), &b.values);
    }
  }

  // True if the flag of the field with this key was given.
  bool Given(const std::string& key) const {
    for (const Bound& b : bound_)
      if (b.field->key == key) return b.option->count() > 0;
    return false;
  }

  // {field key, "--flag"} of every bound field, for NamingFlags (apps/flag_names.h).
  FieldFlags Fields() const {
    FieldFlags fields;
    for (const Bound& b : bound_)
      fields.push_back({b.field->key, "--" + b.field->FlagName()});
    return fields;
  }

  // Documents text as the default of the field with this key instead of the table's (a default
  // the command works out, e.g. from the input); the key must be bound.
  void DocumentDefault(const std::string& key, const std::string& text) {
    for (const Bound& b : bound_)
      if (b.field->key == key) b.option->description(b.field->help + " [default: " + text + "]");
  }

  // Sets every field whose flag was given on *options. Throws codedvo::Error naming the flag
  // for a value the field rejects.
  void Apply(Options* options) const {
    for (const Bound& b : bound_) {
      if (b.option->count() == 0) continue;
      const std::string flag = "--" + b.field->FlagName();
      try {
        b.field->set(ToJson(*b.field, b.values), options);
      } catch (const nlohmann::json::exception& e) {
        throw UsageError(flag + ": " + e.what());
      } catch (const Error& e) {
        throw UsageError(flag + ": " + e.what());
      }
    }
  }

 private:
  struct Bound {
    const Field* field;
    CLI::Option* option;
    std::vector<std::string> values;
  };

  static CLI::Option* Register(CLI::App* command, const Field& field, const std::string& def,
                               std::vector<std::string>* values) {
    const std::string name = "--" + field.FlagName();
    if (field.kind == OptionKind::kBool) return command->add_flag(name, field.help);  // Off.
    const std::string help = field.help + (def.empty() ? "" : " [default: " + def + "]");
    CLI::Option* option = command->add_option(name, *values, help);
    const bool list = field.kind == OptionKind::kNumberList ||
                      field.kind == OptionKind::kIntegerList ||
                      field.kind == OptionKind::kStringList;
    if (!list) {
      option->expected(1);
    } else if (field.list_size > 0) {
      option->expected(static_cast<int>(field.list_size));
    } else {
      option->expected(1, 1 << 16)->delimiter(',');
    }
    if (field.kind == OptionKind::kChoice) option->check(CLI::IsMember(field.choices));
    if (field.kind == OptionKind::kNumber || field.kind == OptionKind::kNumberList)
      option->check(IsNumber().description("NUMBER"));
    if (field.kind == OptionKind::kInteger || field.kind == OptionKind::kIntegerList)
      option->check(
          IntegerIn(std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max())
              .description("INT"));
    return option;
  }

  // The flag's text as the field's JSON value, in the field's unit.
  static nlohmann::json ToJson(const Field& field, const std::vector<std::string>& values) {
    auto number = [&](const std::string& text) { return std::stod(text) * field.flag.scale; };
    switch (field.kind) {
      case OptionKind::kBool:
        return true;
      case OptionKind::kNumber:
        return number(values.at(0));
      case OptionKind::kInteger:
        return std::stoll(values.at(0));
      case OptionKind::kNumberList: {
        nlohmann::json list = nlohmann::json::array();
        for (const std::string& v : values)
          list.push_back(number(v));
        return list;
      }
      case OptionKind::kIntegerList: {
        nlohmann::json list = nlohmann::json::array();
        for (const std::string& v : values)
          list.push_back(std::stoll(v));
        return list;
      }
      case OptionKind::kStringList:
        return values;
      default:
        return values.at(0);
    }
  }

  OptionTable<Options> table_;  // Owns the fields that bound_ points to.
  std::deque<Bound> bound_;     // A deque: the flags keep pointers to each Bound's values.
};

}  // namespace codedvo::apps
