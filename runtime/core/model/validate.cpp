#include "core/model/validate.hpp"

#include <cmath>
#include <filesystem>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "core/model/registry.hpp"
#include "core/model/rules.hpp"
#include "core/util/paths.hpp"
#include "core/util/suggest.hpp"

namespace relief {

std::string format(const Diagnostic& d) {
  std::string s = d.file.empty() ? "<material>" : d.file;
  if (d.line > 0) s += ":" + std::to_string(d.line);
  s += ": ";
  if (d.severity == Diagnostic::Severity::Warning) s += "warning: ";
  if (d.node >= 0) {
    s += "node " + std::to_string(d.node);
    if (!d.node_type.empty()) s += " (" + d.node_type + ")";
    if (!d.port.empty()) s += " port " + d.port;
    s += ": ";
  } else if (!d.port.empty()) {
    s += "port " + d.port + ": ";
  }
  if (!d.field.empty() && d.node < 0) s += d.field + ": ";
  return s + d.message;
}

bool has_errors(const Diagnostics& ds) {
  for (const auto& d : ds)
    if (d.severity == Diagnostic::Severity::Error) return true;
  return false;
}

std::vector<int> reachable_post_order(const Graph& g, int root) {
  std::vector<int> order;
  const Node* out = root >= 0 ? g.find(root) : g.output();
  if (!out) return order;
  // Inputs of each node, in port order (as the registry lists them), so the walk is deterministic.
  const Registry& reg = Registry::instance();
  auto inputs_of = [&](int id) {
    std::vector<int> deps;
    const Node* n = g.find(id);
    const NodeType* t = n ? reg.find(n->type) : nullptr;
    if (!t) return deps;
    for (const PortDesc& p : t->inputs)
      if (const Link* l = g.link_into({id, p.name}); l && g.find(l->from.node)) deps.push_back(l->from.node);
    return deps;
  };
  enum class Mark { None, Open, Done };
  std::unordered_map<int, Mark> mark;
  struct Frame { int id; std::vector<int> deps; size_t next; };
  std::vector<Frame> stack;
  stack.push_back({out->id, inputs_of(out->id), 0});
  mark[out->id] = Mark::Open;
  while (!stack.empty()) {
    Frame& f = stack.back();
    if (f.next < f.deps.size()) {
      int dep = f.deps[f.next++];
      if (mark[dep] == Mark::None) {
        mark[dep] = Mark::Open;
        stack.push_back({dep, inputs_of(dep), 0});  // invalidates f; not used after this
      }
      continue;
    }
    mark[f.id] = Mark::Done;
    order.push_back(f.id);
    stack.pop_back();
  }
  return order;
}

namespace {

struct Checker {
  const Graph& g;
  std::string file;
  Diagnostics out;

  void add(const std::string& code, const Node* n, const std::string& port, const std::string& msg,
           Diagnostic::Severity sev = Diagnostic::Severity::Error, const std::string& field = {}) {
    Diagnostic d;
    d.severity = sev;
    d.code = code;
    d.file = file;
    if (n) {
      d.node = n->id;
      d.node_type = n->type;
    }
    d.port = port;
    d.field = field;
    d.message = msg;
    out.push_back(std::move(d));
  }
};

}  // namespace

namespace {
// Where a stage type is looked for, and how to add one (a type no stage file declares).
std::string where_stages_are(const std::string& type) {
  std::string searched = (resource_dirs().shaders / "stages").string() + " (Relief's)";
  for (const auto& d : Registry::user_dirs()) searched += ", " + d.string();
  return "no stage file in " + searched + " declares it (relief methods lists the types). A user stage is a .glsl file " +
         "whose header says // @stage " + type + ", in a folder given by --stages DIR or RELIEF_STAGES, or in a stages/ " +
         "folder beside the material (docs/STAGES.md)";
}
}  // namespace

Diagnostics validate(const Graph& g, const std::string& file, const ValidateOptions& opt) {
  Checker c{g, file, {}};
  const Registry& reg = Registry::instance();

  std::unordered_map<int, int> count;
  for (const Node& n : g.nodes)
    if (++count[n.id] == 2)
      c.add("duplicate-id", &n, "", "duplicate node id " + std::to_string(n.id) + "; every node needs its own id");

  int outputs = 0;
  for (const Node& n : g.nodes) {
    const NodeType* t = reg.find(n.type);
    if (!t) {
      std::vector<std::string> ids;
      for (const auto& x : reg.types()) ids.push_back(x->id);
      auto broken = reg.broken().find(n.type);
      auto recorded = g.stages.find(n.type);
      c.add("unknown-node-type", &n, "",
            broken != reg.broken().end()
                ? "node type \"" + n.type + "\" did not load from its stage file: " + broken->second
            : recorded != g.stages.end()
                ? "the user stage \"" + n.type + "\" this material was saved with (" + recorded->second.file +
                      ") is not loaded: " + where_stages_are(n.type)
                : "unknown node type \"" + n.type + "\"" + did_you_mean(n.type, ids) + "; " + where_stages_are(n.type));
      continue;
    }
    // A user stage whose file changed since the material was saved: the material may no longer render as it did.
    if (auto recorded = g.stages.find(n.type); t->user && recorded != g.stages.end() && recorded->second.hash != t->source_hash)
      c.add("stage-changed", &n, "",
            "the user stage \"" + n.type + "\" (" + t->source.string() + ") differs from the one this material was saved with (" +
                recorded->second.file + ", " + recorded->second.hash + "); save the material to record this one",
            Diagnostic::Severity::Warning);
    for (const auto& problem : check_branches(n, *t)) c.add(problem.code, &n, "", problem.message, Diagnostic::Severity::Error, problem.port);
    if (t->id == "output" && ++outputs == 2) c.add("duplicate-output", &n, "", "a material has one output node");
    for (const auto& [name, v] : n.params) {
      const ParamDesc* p = t->param(name);
      if (!p) {
        std::vector<std::string> names;
        for (const auto& x : t->params) names.push_back(x.name);
        c.add("unknown-parameter", &n, "", "no parameter \"" + name + "\"" + did_you_mean(name, names), Diagnostic::Severity::Error,
              name);
        continue;
      }
      if (auto problem = check_param(name, *p, v)) c.add(problem->code, &n, "", problem->message, Diagnostic::Severity::Error, name);
      else if (!p->above_soft.empty() && std::isfinite(p->soft_max) && component_count(v.kind) > 0 && v.num[0] > p->soft_max)
        c.add("unusual-value", &n, "", "parameter " + name + ": " + glsl_float(v.num[0]) + " is " + p->above_soft,
              Diagnostic::Severity::Warning, name);
    }
  }
  if (!g.output()) c.add("no-output", nullptr, "", "the material has no output node");

  // Links: both ends must exist, go output -> input, and carry convertible types; one link per input.
  std::set<std::pair<int, std::string>> fed;
  for (const Link& l : g.links) {
    std::string desc = std::to_string(l.from.node) + "." + l.from.port + " -> " + std::to_string(l.to.node) + "." + l.to.port;
    if (auto problem = check_link(g, l)) {
      if (problem->code == "unknown-node-type") continue;  // reported with the node
      if (problem->code != "cycle") {                      // a self-link is reported by the cycle search below
        const Node* at = g.find(problem->node);
        std::string msg = problem->code == "type-mismatch" ? problem->message
                          : problem->message.rfind("refers", 0) == 0 ? "link " + desc + " " + problem->message
                                                                     : "link " + desc + ": " + problem->message;
        c.add(problem->code, at, problem->port, msg);
      }
      if (problem->code == "dangling-link") continue;
    }
    if (!fed.insert({l.to.node, l.to.port}).second)
      c.add("multiple-links", g.find(l.to.node), l.to.port, "input has more than one link; an input takes one");
  }

  // Cycles: iterative three-colour DFS over every node, so a cycle off the output path is found too.
  {
    std::unordered_map<int, std::vector<int>> deps;
    for (const Link& l : g.links)
      if (g.find(l.from.node) && g.find(l.to.node)) deps[l.to.node].push_back(l.from.node);
    std::unordered_map<int, int> colour;  // 0 white, 1 grey, 2 black
    std::set<int> reported;
    for (const Node& start : g.nodes) {
      if (colour[start.id]) continue;
      std::vector<std::pair<int, size_t>> stack{{start.id, 0}};
      colour[start.id] = 1;
      while (!stack.empty()) {
        auto& [id, next] = stack.back();
        auto& ds = deps[id];
        if (next < ds.size()) {
          int d = ds[next++];
          if (colour[d] == 1) {
            if (reported.insert(d).second)
              c.add("cycle", g.find(d), "", "node is part of a cycle (through node " + std::to_string(id) + "); links must not loop");
          } else if (colour[d] == 0) {
            colour[d] = 1;
            stack.push_back({d, 0});
          }
          continue;
        }
        colour[id] = 2;
        stack.pop_back();
      }
    }
  }

  // Required inputs and textures: errors on the nodes that generate code, warnings elsewhere.
  std::unordered_set<int> reachable;
  for (int id : reachable_post_order(g)) reachable.insert(id);
  for (const Node& n : g.nodes) {
    const NodeType* t = reg.find(n.type);
    if (!t) continue;
    auto sev = reachable.count(n.id) ? Diagnostic::Severity::Error : Diagnostic::Severity::Warning;
    for (const PortDesc& p : t->inputs)
      if (p.required && !g.link_into({n.id, p.name}))
        c.add("missing-input", &n, p.name, "required input is not connected (expects " + std::string(to_string(p.type)) + ")", sev);
    // Untrusted materials: a texture path may not leave the material's folder (checked whether or not the
    // files are looked at, and for every node: nothing outside is opened).
    for (const ParamDesc& p : t->params) {
      if (p.kind != ParamKind::Texture) continue;
      const Value* v = g.param(n, p.name);
      std::string why;
      if (v && !v->str.empty() && !g.texture_allowed(v->str, &why))
        c.add("untrusted-path", &n, "", "parameter " + p.name + ": " + why, Diagnostic::Severity::Error, p.name);
    }
    if (!opt.check_textures) continue;
    for (const ParamDesc& p : t->params) {
      if (p.kind != ParamKind::Texture) continue;
      const Value* v = g.param(n, p.name);
      if (!v || v->str.empty()) {
        c.add("no-texture", &n, "", "parameter " + p.name + ": no texture file given", sev, p.name);
        continue;
      }
      std::error_code ec;
      auto path = g.resolve(v->str);
      if (!std::filesystem::is_regular_file(path, ec))
        c.add("missing-texture", &n, "", "parameter " + p.name + ": texture file " + path.string() + " not found", sev, p.name);
    }
  }
  return c.out;
}

}  // namespace relief
