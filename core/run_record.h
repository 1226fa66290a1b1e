// Run records: every subcommand writes one JSON file next to its outputs, {"info": {...},
// "stats": {...}}. info holds the command, inputs and options; stats holds the figures. The
// benchmark tables are built from these records only.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace codedvo {

struct RunRecord {
  nlohmann::json info = nlohmann::json::object();   // Command, inputs, options.
  nlohmann::json stats = nlohmann::json::object();  // Figures the run produced.
};

// Writes {"info": ..., "stats": ...} atomically, adding info.version and info.command
// (if command is not empty) and info.time_utc.
void WriteRunRecord(const std::filesystem::path& path, const std::string& command,
                    const RunRecord& record);

// The project version, e.g. "0.1.0".
const char* CodedvoVersion();

}  // namespace codedvo
