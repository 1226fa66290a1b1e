// libFuzzer target: run records as `codedvo table` reads them (evaluator/result_table.h), then
// formatted as a table in every format.
#include "evaluator/result_table.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = codedvo::fuzz::WriteInput(data, size, "record.json");
  codedvo::fuzz::AcceptOrReject([&] {
    const std::vector<codedvo::ResultRecord> records = {codedvo::ReadResultRecord(path)};
    for (const auto format : {codedvo::TableFormat::kMarkdown, codedvo::TableFormat::kLatex,
                              codedvo::TableFormat::kCsv}) {
      codedvo::TableOptions options;
      options.format = format;
      codedvo::fuzz::AcceptOrReject([&] { codedvo::FormatResultTable(records, options); });
    }
  });
  return 0;
}
