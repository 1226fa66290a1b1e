// libFuzzer target: PSF bank EXR files (optics/psf_bank_io.h), as `codedvo code --bank` reads
// them.
#include "optics/psf_bank_io.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = codedvo::fuzz::WriteInput(data, size, "bank.exr");
  codedvo::fuzz::AcceptOrReject([&] {
    const codedvo::optics::PsfBank bank = codedvo::optics::ReadPsfBank(path, {});
    bank.Check("again");
    bank.parameters.dump();
  });
  return 0;
}
