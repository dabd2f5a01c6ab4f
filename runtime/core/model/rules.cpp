#include "core/model/rules.hpp"

#include <cmath>
#include <cstdio>
#include <deque>
#include <set>

#include "core/util/suggest.hpp"

namespace relief {

namespace {

std::vector<std::string> port_names(const std::vector<PortDesc>& ports) {
  std::vector<std::string> out;
  for (const auto& p : ports) out.push_back(p.name);
  return out;
}

std::string num_text(const ParamDesc& p, double x) {
  if (p.kind == ParamKind::Int && x == std::floor(x) && std::fabs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string node_text(const Node& n) { return "node " + std::to_string(n.id) + " (" + n.type + ")"; }

}  // namespace

std::optional<RuleProblem> check_param(const std::string& name, const ParamDesc& p, const Value& v) {
  auto problem = [&](const char* code, const std::string& msg) { return RuleProblem{code, "parameter " + name + ": " + msg, -1, {}}; };
  if (v.kind != p.kind)
    return problem("parameter-type", "expected " + std::string(to_string(p.kind)) + ", got " + std::string(to_string(v.kind)));
  if (p.kind == ParamKind::Enum) {
    std::string list;
    for (const auto& c : p.choices) {
      if (c == v.str) return std::nullopt;
      list += (list.empty() ? "" : ", ") + c;
    }
    return problem("out-of-range", "\"" + v.str + "\" is not one of " + list);
  }
  for (int i = 0; i < component_count(p.kind); ++i) {
    double x = v.num[i];
    if (!std::isfinite(x)) return problem("out-of-range", "value is not a finite number");
    if (p.kind == ParamKind::Bool) continue;
    if (x < p.min || x > p.max)
      return problem("out-of-range", num_text(p, x) + " is outside [" + num_text(p, p.min) + ", " + num_text(p, p.max) + "]");
    if (p.kind == ParamKind::Int && x != std::floor(x)) return problem("out-of-range", num_text(p, x) + " is not a whole number");
  }
  return std::nullopt;
}

std::optional<RuleProblem> check_link(const Graph& g, const Link& l) {
  const Node* from = g.find(l.from.node);
  const Node* to = g.find(l.to.node);
  if (!from || !to) {
    const Node* there = to ? to : from;
    return RuleProblem{"dangling-link",
                       "refers to node " + std::to_string(from ? l.to.node : l.from.node) + ", which does not exist",
                       there ? there->id : -1, to ? l.to.port : l.from.port};
  }
  const Registry& reg = Registry::instance();
  const NodeType* ft = reg.find(from->type);
  const NodeType* tt = reg.find(to->type);
  if (!ft || !tt) {
    const Node* bad = ft ? to : from;
    return RuleProblem{"unknown-node-type", node_text(*bad) + " has an unknown type", bad->id, {}};
  }
  const PortDesc* op = ft->output(l.from.port);
  if (!op) {
    if (ft->input(l.from.port))
      return RuleProblem{"dangling-link", "links start at an output pin; '" + l.from.port + "' is an input of " + node_text(*from),
                         from->id, l.from.port};
    return RuleProblem{"dangling-link", from->type + " has no output port \"" + l.from.port + "\"" + did_you_mean(l.from.port, port_names(ft->outputs)),
                       from->id, l.from.port};
  }
  const PortDesc* ip = tt->input(l.to.port);
  if (!ip) {
    if (tt->output(l.to.port))
      return RuleProblem{"dangling-link", "links end at an input pin; '" + l.to.port + "' is an output of " + node_text(*to),
                         to->id, l.to.port};
    return RuleProblem{"dangling-link", to->type + " has no input port \"" + l.to.port + "\"" + did_you_mean(l.to.port, port_names(tt->inputs)),
                       to->id, l.to.port};
  }
  if (l.from.node == l.to.node) return RuleProblem{"cycle", "a node cannot feed itself", to->id, l.to.port};
  if (!convertible(op->type, ip->type))
    return RuleProblem{"type-mismatch",
                       "expected " + std::string(to_string(ip->type)) + ", but " + node_text(*from) + " port " + l.from.port +
                           " gives " + std::string(to_string(op->type)),
                       to->id, l.to.port};
  return std::nullopt;
}

bool closes_cycle(const Graph& g, const Endpoint& from, const Endpoint& to) {
  std::deque<int> todo{to.node};
  std::set<int> seen{to.node};
  while (!todo.empty()) {
    int n = todo.front();
    todo.pop_front();
    if (n == from.node) return true;
    for (const auto& l : g.links)
      if (l.from.node == n && seen.insert(l.to.node).second) todo.push_back(l.to.node);
  }
  return false;
}

std::vector<RuleProblem> check_branches(const Node& n, const NodeType& t) {
  std::vector<RuleProblem> out;
  auto add = [&](const std::string& code, const std::string& field, const std::string& msg) {
    out.push_back({code, msg, n.id, field});
  };
  if (!t.has_branches) {
    if (!n.branches.empty()) add("bad-branches", "branches", "only a dispatch node has branches; " + t.id + " runs one stage");
    return out;
  }
  if (n.branches.empty()) add("bad-branches", "branches", "a dispatch node needs at least one branch (a parallax stage to run)");
  const Registry& reg = Registry::instance();
  double last = 0;
  for (size_t i = 0; i < n.branches.size(); ++i) {
    const Branch& b = n.branches[i];
    std::string w = "branches[" + std::to_string(i) + "]";
    const NodeType* bt = reg.find(b.method);
    if (!bt || bt->family != Family::Parallax || bt->has_branches) {
      std::vector<std::string> ids;
      for (const NodeType* x : reg.of_family(Family::Parallax))
        if (!x->has_branches) ids.push_back(x->id);
      add("bad-branches", w + ".method",
          "\"" + b.method + "\" is not a parallax stage a branch can run" + did_you_mean(b.method, ids) + " (relief methods)");
    } else {
      for (const auto& [name, v] : b.params) {
        // Only the stage's own parameters: depth, reference plane and the options belong to the dispatch node.
        const ParamDesc* p = bt->own_param(name);
        if (!p) {
          add("unknown-parameter", w + ".params." + name,
              b.method + " has no parameter \"" + name + "\" of its own (depth and the options are the dispatch node's)");
          continue;
        }
        if (auto problem = check_param(name, *p, v)) add(problem->code, w + ".params." + name, problem->message);
      }
    }
    bool final = i + 1 == n.branches.size();
    if (!std::isnan(b.min_texels)) {
      // A footprint branch (minified pixels): before the angle branches, with any view angle limit of its own.
      if (final)
        add("bad-branches", w + ".min_texels", "the last branch takes every remaining pixel: leave min_texels out (it is " +
                                                   glsl_float(b.min_texels) + ")");
      else if (!(b.min_texels > 0) || !std::isfinite(b.min_texels) || b.min_texels > 1e6)
        add("bad-branches", w + ".min_texels", "expected texels per pixel above 0 (at most 1e6), got " + glsl_float(b.min_texels));
      else if (i > 0 && std::isnan(n.branches[i - 1].min_texels))
        add("bad-branches", w + ".min_texels", "branches with min_texels come first, before the view-angle branches");
      if (!final && !std::isnan(b.max_angle) && !(b.max_angle > 0 && b.max_angle < 90))
        add("bad-branches", w + ".max_angle", "expected degrees above 0 and below 90, got " + glsl_float(b.max_angle));
      continue;
    }
    if (final) {
      if (std::isfinite(b.max_angle) && b.max_angle < 90)
        add("bad-branches", w + ".max_angle", "the last branch takes every remaining view: leave max_angle out (it is " +
                                                  glsl_float(b.max_angle) + ")");
    } else if (!std::isfinite(b.max_angle) || b.max_angle <= last || b.max_angle >= 90) {
      add("bad-branches", w + ".max_angle",
          "every branch but the last needs max_angle, in degrees, above the previous branch's (" + glsl_float(last) +
              ") and below 90");
    } else {
      last = b.max_angle;
    }
  }
  return out;
}

}  // namespace relief
