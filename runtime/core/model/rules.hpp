// The rules a material obeys, in one place: validation reports them for a whole graph (validate.cpp), the
// editor's document refuses an edit that breaks them (document.cpp). Both use these functions, so a material
// the editor lets you make is one `relief validate` accepts, with the same words.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/model/graph.hpp"
#include "core/model/registry.hpp"

namespace relief {

struct RuleProblem {
  std::string code;     // the diagnostic class: parameter-type, out-of-range, dangling-link, type-mismatch, cycle
  std::string message;  // what is wrong, without the file or node prefix
  int node = -1;        // the node it belongs to (links: the end that is at fault)
  std::string port;
};

// A parameter value against its declaration: kind, finite numbers within the range, whole numbers for ints, one
// of the choices for enums.
std::optional<RuleProblem> check_param(const std::string& name, const ParamDesc& p, const Value& v);

// A node's per-pixel branches (Node::branches) against its type: only a dispatch type holds them, and it holds at
// least one; each runs a parallax stage other than a dispatch, with parameters of that stage within their ranges;
// limits rise strictly within (0, 90) degrees and only the last branch has none. `port` carries the field
// ("branches[1].params.max_steps").
std::vector<RuleProblem> check_branches(const Node& n, const NodeType& t);

// One link on its own: both nodes exist and have known types, it runs from an output to an input, the types
// convert, and a node does not feed itself. Cycles through other nodes and one-link-per-input are graph rules
// (closes_cycle, validate).
std::optional<RuleProblem> check_link(const Graph& g, const Link& l);

// Whether adding the link from -> to would close a cycle (`from` reachable downstream of `to`).
bool closes_cycle(const Graph& g, const Endpoint& from, const Endpoint& to);

}  // namespace relief
