// Validation before code generation: structured errors naming the node and port.
#pragma once
#include <string>
#include <vector>

#include "core/util/diagnostics.hpp"
#include "core/model/graph.hpp"

namespace relief {

struct ValidateOptions {
  bool check_textures = true;  // missing texture files are errors (reachable nodes) or warnings
};

Diagnostics validate(const Graph& g, const std::string& file, const ValidateOptions& opt = {});

// Ids of the nodes reachable from the output node by walking links backwards, in post-order
// (inputs before the node that uses them). Iterative; stops at cycles (validation reports them).
std::vector<int> reachable_post_order(const Graph& g, int root = -1);  // root -1: the output node

}  // namespace relief
