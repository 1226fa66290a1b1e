// libFuzzer target: JSON option files (core/json_fields.h's ParseJsonText, then the strict
// readers of `codedvo psf --config` and `codedvo code --code-config`).
#include <string>

#include "core/json_fields.h"
#include "optics/coded_frame.h"
#include "optics/optics_options.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  codedvo::fuzz::AcceptOrReject([&] {
    const nlohmann::json json = codedvo::ParseJsonText(text, "config.json");
    codedvo::fuzz::AcceptOrReject(
        [&] { codedvo::optics::OpticsOptions::FromJson(json, "config.json").Check(); });
    codedvo::fuzz::AcceptOrReject([&] {
      codedvo::optics::CodeFrameOptions options;
      options.ReadJson(json, "config.json");
      options.Check();
      options.ToJson().dump();
    });
  });
  return 0;
}
