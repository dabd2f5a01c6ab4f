// The parallax family of stage files (parallax_family.cpp): the placeholders its @call and @define may use
// besides a stage's own parameters. node_type_from and dispatch_node_type are declared with the reader
// (stage_decl.hpp).
#pragma once
#include <set>
#include <string>

namespace relief {

// $uv $view $start $delta $dx $dy $hit_d
const std::set<std::string>& parallax_placeholders();

}  // namespace relief
