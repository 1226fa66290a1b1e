// codedvo table RESULTS...: merges run records ({info, stats}) into one Markdown, LaTeX or CSV
// table; the source column names the record of each row.
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/eval_inputs.h"
#include "apps/flag_names.h"
#include "apps/option_flags.h"
#include "core/atomic_file.h"
#include "core/run_record.h"
#include "evaluator/result_table.h"

namespace codedvo::apps {
namespace {

struct TableFlags {
  std::vector<std::filesystem::path> records;
  std::filesystem::path out;
  std::unique_ptr<OptionFlags<TableOptions>> options;  // One flag per TableOptions field.
};

void RunTable(const TableFlags& flags, const CommandContext& context) {
  TableOptions options;
  flags.options->Apply(&options);
  options.Check();
  std::vector<ResultRecord> records;
  for (const auto& path : flags.records)
    records.push_back(ReadResultRecord(path));
  const std::string table = FormatResultTable(records, options);
  if (flags.out.empty()) {
    std::printf("%s", table.c_str());
    return;
  }
  AtomicFileSet outputs;  // The table and its record together.
  outputs.Write(flags.out,
                [&](const std::filesystem::path& temp) { WriteTextFileAtomically(temp, table); });
  RunRecord record;
  record.stage = "table";
  record.options = TableOptions::Table().ToJson(options);
  record.inputs["records"] = nlohmann::json::array();
  for (const auto& path : flags.records)
    record.inputs["records"].push_back(path.string());
  record.outputs = {flags.out.string()};
  record.stats["rows"] = static_cast<int>(records.size());
  outputs.Write(RecordPathFor(flags.out), [&](const std::filesystem::path& temp) {
    WriteRunRecord(temp, context.command_line, record);
  });
  outputs.Commit();
}

}  // namespace

void AddTableCommand(CLI::App& app, const CommandContext& context) {
  auto flags = std::make_shared<TableFlags>();
  CLI::App* command =
      app.add_subcommand("table", "Merge result records ({info, stats} JSON) into one table");
  command->add_option("records", flags->records, "Run record JSON files, one row each")
      ->required()
      ->check(CLI::ExistingFile);
  flags->options = std::make_unique<OptionFlags<TableOptions>>(command, TableOptions::Table());
  command->add_option("--out", flags->out,
                      "Write the table here (atomic; its run record goes beside it) instead of "
                      "stdout");
  command->callback(
      NamingFlags(flags->options->Fields(), [flags, &context] { RunTable(*flags, context); }));
}

}  // namespace codedvo::apps
