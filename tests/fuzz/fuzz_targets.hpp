// The bodies of the fuzz targets, shared by the libFuzzer entry points (tests/fuzz/fuzz_*.cpp, built with
// clang and -DRELIEF_FUZZ=ON) and by the regression test that replays every saved input
// (tests/fuzz/regressions/<target>/) in the ordinary suite. Each checks properties, not only "no crash":
// a property that fails calls abort() so that the fuzzer records the input.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace relief::fuzz {

// parse_material on arbitrary text; what parses must serialize, parse again and serialize to the same text.
void material(const uint8_t* data, size_t size);
// parse, validate, generate for every target; every generated line has an origin; the checked targets pass
// glslang whenever generation succeeded.
void codegen(const uint8_t* data, size_t size);
// load_image on arbitrary bytes under several extensions; what loads has a sane size and finite pixels
// (or NaN/Inf only where the file format carries floats).
void image(const uint8_t* data, size_t size);
// A user stage file's text through the header reader and the loop check (core/stages/loop_bounds.hpp): no
// crash, every problem on a line of the text, the same problems twice, and a text it accepts keeps being
// accepted with a harmless line added before it (the check reads structure, not positions).
void stage_file(const uint8_t* data, size_t size);

}  // namespace relief::fuzz
