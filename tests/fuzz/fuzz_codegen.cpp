// libFuzzer entry point for relief::fuzz::codegen (tests/fuzz/fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  relief::fuzz::codegen(data, size);
  return 0;
}
