#include "apps/flag_checks.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <regex>

namespace codedvo::apps {
namespace {

// text as a whole integer, or false.
bool ParseInteger(const std::string& text, long long* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end && !text.empty();
}

// text as a whole number (strtod syntax), or false.
bool ParseNumber(const std::string& text, double* value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

std::string Quoted(const std::string& text) {
  return "'" + text + "'";
}

CLI::Validator NumberCheck(double min, bool strict) {
  return CLI::Validator(
      [min, strict](std::string& text) -> std::string {
        double v = 0;
        if (!ParseNumber(text, &v)) return Quoted(text) + " is not a number";
        if (!std::isfinite(v)) return "must be a finite number, got " + text;
        if (strict ? v <= min : v < min)
          return std::string("must be ") + (strict ? "> " : ">= ") + NumberText(min) + ", got " +
                 text;
        return "";
      },
      "", "");
}

}  // namespace

CLI::Validator IntegerIn(long long min, long long max) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        long long v = 0;
        if (!ParseInteger(text, &v)) return Quoted(text) + " is not an integer";
        if (v >= min && v <= max) return "";
        // Bounds at the type's end are not worth printing: "must be >= 0", not "[0, 2^31 - 1]".
        const bool open_max = max >= std::numeric_limits<int>::max();
        const bool open_min = min <= std::numeric_limits<int>::min();
        if (open_max && v < min) return "must be >= " + std::to_string(min) + ", got " + text;
        if (open_min && v > max) return "must be <= " + std::to_string(max) + ", got " + text;
        return "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + text;
      },
      "", "");
}

CLI::Validator IsNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        return ParseNumber(text, &v) ? "" : Quoted(text) + " is not a number";
      },
      "", "");
}

CLI::Validator NumberAbove(double min) {
  return NumberCheck(min, true);
}

CLI::Validator NumberAtLeast(double min) {
  return NumberCheck(min, false);
}

void AddTypeChecks(CLI::App* app) {
  for (CLI::Option* option : app->get_options()) {
    const std::string type = option->get_type_name();
    const std::string base = type.substr(0, type.find(':'));
    if (base == "INT") {
      option->check(
          IntegerIn(std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max()));
    } else if (base == "UINT") {
      option->check(IntegerIn(0, std::numeric_limits<long long>::max()));
    } else if (base == "FLOAT") {
      option->check(IsNumber());
    }
  }
  for (CLI::App* sub : app->get_subcommands({}))
    AddTypeChecks(sub);
}

std::string UsageMessage(const CLI::App& app, const CLI::ParseError& error) {
  const std::string message = OneLine(error.what());
  std::smatch m;
  if (message == "A subcommand is required") {
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({}))
      names += (names.empty() ? "" : ", ") + sub->get_name();
    return "a subcommand is required (" + names + ")";
  }
  if (std::regex_match(message, m, std::regex(R"((\S+): \d+ required \S+ missing)")))
    return m[1].str() + ": a value is required";
  if (std::regex_match(message, m, std::regex(R"(Could not convert: (\S+) = (.*))")))
    return m[1].str() + ": " + Quoted(m[2].str()) + " is not a valid value";
  if (std::regex_match(message, m, std::regex(R"((\S+): File does not exist: (.*))")))
    return m[2].str() + ": file not found (" + m[1].str() + ")";
  return message;
}

// "i/N" -> (i, N), 0 <= i < N. Throws naming the flag and value otherwise.
void ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t used_i = 0, used_n = 0;
    *index = std::stoi(text.substr(0, slash), &used_i);
    *count = std::stoi(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw UsageError("--shard '" + text + "': expected i/N, e.g. 0/8");
  }
  if (*count < 1 || *index < 0 || *index >= *count)
    throw UsageError("--shard '" + text + "': need 0 <= i < N");
}

std::string ShardRecordSuffix(int index, int count) {
  if (count == 1) return ".json";
  return ".shard-" + std::to_string(index) + "-of-" + std::to_string(count) + ".json";
}

}  // namespace codedvo::apps
