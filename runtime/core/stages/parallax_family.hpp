// The parallax family of stage files (parallax_family.cpp): the placeholders its @call and @define may use
// besides a stage's own parameters, and its node types (dispatch_node_type is declared with the reader,
// stage_decl.hpp).
#pragma once
#include <set>
#include <string>

#include "core/model/registry.hpp"

namespace relief {

struct StageDecl;

// $uv $view $start $delta $dx $dy $hit_d
const std::set<std::string>& parallax_placeholders();

// The registry entry for a parallax stage file: the frame's ports, the common parameters and options, the emitter.
NodeType parallax_node_type(const StageDecl& d, bool user);

}  // namespace relief
