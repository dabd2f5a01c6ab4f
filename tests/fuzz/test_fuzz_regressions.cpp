// Replays every saved fuzzer finding (tests/fuzz/regressions/<target>/) and every seed (tests/fuzz/corpus/)
// through the fuzz targets' bodies in the ordinary suite, so that what a fuzzer once found stays fixed
// without clang or libFuzzer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz_targets.hpp"

namespace fs = std::filesystem;

namespace {
int replay(const fs::path& dir, void (*body)(const uint8_t*, size_t)) {
  int n = 0;
  if (!fs::is_directory(dir)) return 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    SCOPED_TRACE(e.path().string());
    body(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    ++n;
  }
  return n;
}
const fs::path kDir = fs::path(RELIEF_TEST_DIR) / "fuzz";
}  // namespace

TEST(FuzzRegressions, MaterialInputsParseOrAreRefusedWithAMessage) {
  int n = replay(kDir / "corpus" / "material", relief::fuzz::material) + replay(kDir / "regressions" / "material", relief::fuzz::material);
  EXPECT_GT(n, 10);
}

TEST(FuzzRegressions, CodegenInputsGenerateValidShadersOrErrors) {
  int n = replay(kDir / "corpus" / "material", relief::fuzz::codegen) + replay(kDir / "regressions" / "codegen", relief::fuzz::codegen);
  EXPECT_GT(n, 10);
}

TEST(FuzzRegressions, ImageInputsLoadOrAreRefusedWithAMessage) {
  int n = replay(kDir / "corpus" / "image", relief::fuzz::image) + replay(kDir / "regressions" / "image", relief::fuzz::image);
  EXPECT_GT(n, 5);
}

TEST(FuzzRegressions, StageFilesPassTheLoopCheckOrNameTheirLine) {
  int n = replay(kDir / "corpus" / "stage_file", relief::fuzz::stage_file) +
          replay(kDir / "regressions" / "stage_file", relief::fuzz::stage_file);
  EXPECT_GT(n, 5);
}
