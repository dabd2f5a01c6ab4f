// The loops of a user stage file, checked so that no input makes one unbounded (docs/STAGES.md, "Loops").
//
// A GPU runs a shader's loop for as long as it takes: one that never ends hangs the device (llvmpipe stops every
// loop after 65535 iterations, so a test "passes" here where a GPU would hang). Relief's own stages bound every
// loop by a constant and break early; a user stage file must do the same:
// - no `while` and no `do` loops;
// - each `for` loop is `for (int I = A; I < B; ++I)` (or `<=`, `I++`, `I += N` with N > 0), where A and B are int
//   literals, constants (`#define NAME 16`, `const int NAME = 16;` in the stage's files or shaders/common), or a
//   @define macro that is exactly one int parameter (`@define STEPS $max_steps`: the bound is the parameter's
//   declared maximum, and the generated code clamps it to the declared range, so that a host setting the uniform
//   cannot raise it);
// - the body never assigns I;
// - a loop runs at most kMaxLoopIterations times, and loops nested in one another at most kMaxNestedIterations
//   in all (Relief's relaxed cone stepping nests a 32-step search in 8192 steps, each ending early).
// What is not checked: loops reached through a function called inside another loop (each loop is bounded; the
// product across calls is the stage author's).
#pragma once
#include <map>
#include <string>
#include <vector>

namespace relief::stage_loops {

constexpr long kMaxLoopIterations = 65536;
constexpr long kMaxNestedIterations = 1L << 20;

struct Problem {
  int line = 0;  // 1-based in the text checked
  std::string message;
};

struct Names {
  std::map<std::string, long> constants;         // NAME -> value (#define NAME N, const int NAME = N)
  std::map<std::string, std::pair<long, long>> params;  // @define macro of one int parameter -> its [min, max]
};

// The int constants a file defines (#define NAME N, const int NAME = N;), added to `out`.
void collect_constants(const std::string& glsl, std::map<std::string, long>* out);

// Every loop of `glsl` against the rules above; `used_params` receives the @define macros used as bounds.
std::vector<Problem> check(const std::string& glsl, const Names& names, std::vector<std::string>* used_params = nullptr);

}  // namespace relief::stage_loops
