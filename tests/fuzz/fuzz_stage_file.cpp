// libFuzzer entry point for relief::fuzz::stage_file (tests/fuzz/fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  relief::fuzz::stage_file(data, size);
  return 0;
}
