#include "core/run_record.h"

#include <ctime>

#include "core/atomic_file.h"
#include "core/error.h"

#ifndef CODEDVO_VERSION
#define CODEDVO_VERSION "unknown"
#endif

namespace codedvo {

const char* CodedvoVersion() {
  return CODEDVO_VERSION;
}

void WriteRunRecord(const std::filesystem::path& path, const std::string& command,
                    const RunRecord& record) {
  Ensure(!record.stage.empty(), path.string() + ": run record without a stage");
  nlohmann::json json;
  json["info"] = {{"stage", record.stage},
                  {"inputs", record.inputs},
                  {"options", record.options},
                  {"outputs", record.outputs}};
  if (!record.label.empty()) json["info"]["label"] = record.label;
  json["info"]["version"] = CodedvoVersion();
  if (!command.empty()) json["info"]["command"] = command;
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(stamp, sizeof(stamp), "%Y-%m-%dT%H:%M:%SZ", &utc);
  json["info"]["time_utc"] = stamp;
  json["stats"] = record.stats;
  WriteTextFileAtomically(path, json.dump(2) + "\n");
}

}  // namespace codedvo
