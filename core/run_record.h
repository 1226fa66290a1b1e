// Run records: every subcommand writes one JSON file next to its outputs, in one layout:
//   {"info": {"stage", "label" (optional), "command", "version", "time_utc",
//             "inputs": {...}, "options": {...}, "outputs": [...]},
//    "stats": {...}}
// inputs: the files read and what was found in them; options: every option in force, defaults
// included; outputs: the files and folders written; stats: the figures. Only info.time_utc
// varies between identical runs. The benchmark tables are built from these records only.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace codedvo {

struct RunRecord {
  std::string stage;                                  // The subcommand, e.g. "code", "eval ate".
  std::string label;                                  // Optional row name for tables.
  nlohmann::json inputs = nlohmann::json::object();   // Files read and what they held.
  nlohmann::json options = nlohmann::json::object();  // Every option in force.
  nlohmann::json outputs = nlohmann::json::array();   // Files and folders written.
  nlohmann::json stats = nlohmann::json::object();    // Figures the run produced.
};

// Writes the record atomically in the layout above, adding info.version, info.command (if
// command is not empty) and info.time_utc. Throws if stage is empty.
void WriteRunRecord(const std::filesystem::path& path, const std::string& command,
                    const RunRecord& record);

// The project version, e.g. "0.1.0".
const char* CodedvoVersion();

}  // namespace codedvo
