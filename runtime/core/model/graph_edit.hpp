// Operations on a material graph that editing needs and the tools share: the link rule with its cycle check,
// what separates two versions of a graph, a node's type swapped, links into inputs a type lacks dropped, and
// texture paths rebased. The editor's document (edit/document.hpp) makes undo steps of them; the fit, `relief
// trace --method` and the export use them directly.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "core/model/graph.hpp"

namespace relief {

// "node 3 (pom)", or "node 3" when the graph has no such node: how messages about an edit name a node.
std::string node_name(const Graph& g, int id);

// Whether output `from` may feed input `to`: both ports exist with the right direction, the types convert,
// and the link closes no cycle. `reason` says why not ("float cannot feed a vec2 input" ...).
bool can_link(const Graph& g, const Endpoint& from, const Endpoint& to, std::string* reason);

// What separates two versions of a graph, for the editor to do the least work: nothing, only the canvas
// (positions, labels), only live parameters (uniform updates), or the structure (regenerate the shader).
enum class ChangeKind { None, Layout, Live, Structural };
struct LiveChange {
  int node = 0;
  std::string param;
  Value value;
};
ChangeKind classify_change(const Graph& before, const Graph& after, std::vector<LiveChange>* live = nullptr);

// Node `node` becomes a `type` node: parameters the new type lacks (or holds as another kind) are dropped,
// links are kept. False if the node or the type does not exist. (Document::set_type also checks the links.)
bool swap_node_type(Graph& g, int node, const std::string& type);
// Removes the links into inputs the node's type does not have (after a type change: a slope stage's normal map
// input when the node became another stage); the nodes that fed them stay.
void drop_links_into_missing_inputs(Graph& g, int node);

// Texture paths made relative to `new_base` (what "save as" into another folder needs).
void rebase_textures(Graph& g, const std::filesystem::path& new_base);

}  // namespace relief
