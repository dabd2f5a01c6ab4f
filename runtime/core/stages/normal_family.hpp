// The normal family of stage files (normal_family.cpp): a stage that turns a texture or a height field into a
// world-space normal. What the family adds around a stage's own declaration (docs/STAGES.md):
// - ports: the stage's @input lines, then `uv` (where to evaluate: the displaced uv); one output, `normal`;
// - with a height-field input: the parameters `follow_depth` and `depth` before the stage's own, and the macros
//   RELIEF_HEIGHT / RELIEF_HEIGHT_TEXEL naming that field's functions in the stage's files;
// - the placeholders of normal_placeholders() in @call and @define, each bringing the frame it names into the
//   shader (the node type's `needs` come from them).
#pragma once
#include <set>
#include <string>

#include "core/model/registry.hpp"

namespace relief {

struct StageDecl;

// $uv $tbn $geometric_normal $normal_matrix, and $depth where the stage has a height-field input.
const std::set<std::string>& normal_placeholders();

// The registry entry for a normal stage file.
NodeType normal_node_type(const StageDecl& d, bool user);

}  // namespace relief
