#include "core/edit/document.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <deque>
#include <set>

#include <nlohmann/json.hpp>

#include "core/util/atomic_file.hpp"
#include "core/model/material_io.hpp"
#include "core/model/registry.hpp"
#include "core/model/rules.hpp"

namespace fs = std::filesystem;

namespace relief {

namespace {

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

Document::Document() = default;

void Document::reset(Graph g, fs::path path, bool dirty) {
  graph_ = std::move(g);
  path_ = std::move(path);
  steps_.clear();
  step_revisions_.clear();
  cursor_ = 0;
  merge_open_ = false;
  base_revision_ = revision_ = next_revision_++;
  saved_revision_ = dirty ? 0 : revision_;
}

std::string Document::title() const {
  std::string t = path_.empty() ? "untitled" : path_.filename().string();
  return dirty() ? t + " *" : t;
}

bool Document::apply(const std::string& label, const std::string& merge_key, const std::function<bool(Graph&)>& edit) {
  Graph next = graph_;
  if (!edit(next)) return false;
  if (classify_change(graph_, next) == ChangeKind::None) return true;
  bool merge = merge_open_ && !merge_key.empty() && cursor_ > 0 && cursor_ == steps_.size() &&
               steps_[cursor_ - 1].merge_key == merge_key;
  if (merge) {
    steps_[cursor_ - 1].after = next;
    step_revisions_[cursor_ - 1] = next_revision_++;
  } else {
    steps_.resize(cursor_);
    step_revisions_.resize(cursor_);
    steps_.push_back({label, graph_, next, merge_key});
    step_revisions_.push_back(next_revision_++);
    ++cursor_;
  }
  merge_open_ = !merge_key.empty();
  graph_ = std::move(next);
  revision_ = step_revisions_[cursor_ - 1];
  return true;
}

int Document::add_node(const std::string& type, double x, double y, std::string* error) {
  const NodeType* t = Registry::instance().find(type);
  if (!t) {
    if (error) *error = "unknown node type '" + type + "'";
    return -1;
  }
  int id = graph_.next_id();
  bool ok = apply("add " + type, "", [&](Graph& g) {
    Node n;
    n.id = id;
    n.type = type;
    n.x = x;
    n.y = y;
    g.nodes.push_back(std::move(n));
    return true;
  });
  return ok ? id : -1;
}

bool Document::remove_nodes(const std::vector<int>& ids, std::string* error) {
  for (int id : ids)
    if (!graph_.find(id)) {
      if (error) *error = "no node " + std::to_string(id);
      return false;
    }
  if (ids.empty()) return true;
  std::set<int> gone(ids.begin(), ids.end());
  return apply(ids.size() == 1 ? "delete " + node_name(graph_, ids[0]) : "delete " + std::to_string(ids.size()) + " nodes", "",
               [&](Graph& g) {
                 std::erase_if(g.nodes, [&](const Node& n) { return gone.count(n.id) > 0; });
                 std::erase_if(g.links, [&](const Link& l) { return gone.count(l.from.node) || gone.count(l.to.node); });
                 return true;
               });
}

bool Document::connect(const Endpoint& from, const Endpoint& to, std::string* error) {
  return apply("link " + std::to_string(from.node) + "." + from.port + " -> " + std::to_string(to.node) + "." + to.port, "",
               [&](Graph& g) {
                 // The check runs on the graph without the link this one replaces.
                 std::erase_if(g.links, [&](const Link& l) { return l.to == to; });
                 if (!can_link(g, from, to, error)) return false;
                 g.links.push_back({from, to});
                 return true;
               });
}

bool Document::disconnect(const Endpoint& to, std::string* error) {
  if (!graph_.link_into(to)) {
    if (error) *error = "nothing is linked into node " + std::to_string(to.node) + " port " + to.port;
    return false;
  }
  return apply("unlink " + std::to_string(to.node) + "." + to.port, "", [&](Graph& g) {
    std::erase_if(g.links, [&](const Link& l) { return l.to == to; });
    return true;
  });
}

bool Document::move_nodes(const std::vector<int>& ids, double dx, double dy, bool merge) {
  if (!std::isfinite(dx) || !std::isfinite(dy)) return false;
  std::set<int> which(ids.begin(), ids.end());
  std::string key;
  if (merge) {
    key = "move";
    for (int id : which) key += ":" + std::to_string(id);
  }
  return apply("move", key, [&](Graph& g) {
    for (auto& n : g.nodes)
      if (which.count(n.id)) {
        n.x += dx;
        n.y += dy;
      }
    return true;
  });
}

bool Document::set_param(int node, const std::string& name, const Value& v, bool merge, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = node_name(graph_, node) + " parameter " + name + ": " + why;
    return false;
  };
  const Node* n = graph_.find(node);
  if (!n) return fail("no such node");
  const NodeType* t = Registry::instance().find(n->type);
  const ParamDesc* d = t ? t->param(name) : nullptr;
  if (!d) return fail("the node type has no such parameter");
  if (auto problem = check_param(name, *d, v)) {
    if (error) *error = node_name(graph_, node) + " " + problem->message;
    return false;
  }
  return apply("set " + name + " of " + node_name(graph_, node), merge ? "param:" + std::to_string(node) + ":" + name : "",
               [&](Graph& g) {
                 g.find(node)->params[name] = v;
                 return true;
               });
}

bool Document::reset_param(int node, const std::string& name, std::string* error) {
  const Node* n = graph_.find(node);
  if (!n) {
    if (error) *error = "no node " + std::to_string(node);
    return false;
  }
  return apply("reset " + name + " of " + node_name(graph_, node), "", [&](Graph& g) {
    g.find(node)->params.erase(name);
    return true;
  });
}

bool Document::set_label(int node, const std::string& label) {
  if (!graph_.find(node)) return false;
  return apply("rename " + node_name(graph_, node), "label:" + std::to_string(node), [&](Graph& g) {
    g.find(node)->label = label;
    return true;
  });
}

bool Document::set_type(int node, const std::string& type, std::string* error) {
  const Node* n = graph_.find(node);
  const NodeType* t = Registry::instance().find(type);
  if (!n || !t) {
    if (error) *error = !n ? "no node " + std::to_string(node) : "unknown node type '" + type + "'";
    return false;
  }
  return apply("change " + node_name(graph_, node) + " to " + type, "", [&](Graph& g) {
    swap_node_type(g, node, type);
    for (const auto& l : g.links) {
      std::string why;
      if ((l.to.node == node || l.from.node == node) && !can_link(g, l.from, l.to, &why)) {
        if (error) *error = "cannot change " + node_name(graph_, node) + " to " + type + ": " + why;
        return false;
      }
    }
    return true;
  });
}

void Document::replace(Graph g, const std::string& label) {
  g.base_dir = graph_.base_dir;
  apply(label, "", [&](Graph& x) {
    x = std::move(g);
    return true;
  });
}

std::string Document::copy(const std::vector<int>& ids) const {
  std::set<int> which(ids.begin(), ids.end());
  Graph sub;
  sub.name = "clipboard";
  sub.base_dir = graph_.base_dir;
  for (const auto& n : graph_.nodes)
    if (which.count(n.id)) sub.nodes.push_back(n);
  for (const auto& l : graph_.links)
    if (which.count(l.from.node) && which.count(l.to.node)) sub.links.push_back(l);
  return serialize_material(sub);
}

std::vector<int> Document::paste(const std::string& text, double dx, double dy, std::string* error) {
  LoadResult r = parse_material(text, "<clipboard>", graph_.base_dir);
  if (!r.graph) {
    if (error) *error = r.diagnostics.empty() ? "the clipboard holds no material text" : format(r.diagnostics.front());
    return {};
  }
  std::map<int, int> ids;
  int next = graph_.next_id();
  for (const auto& n : r.graph->nodes) ids[n.id] = next++;
  std::vector<int> added;
  apply("paste " + std::to_string(ids.size()) + " nodes", "", [&](Graph& g) {
    for (Node n : r.graph->nodes) {
      n.id = ids[n.id];
      n.x += dx;
      n.y += dy;
      added.push_back(n.id);
      g.nodes.push_back(std::move(n));
    }
    for (Link l : r.graph->links) {
      l.from.node = ids[l.from.node];
      l.to.node = ids[l.to.node];
      g.links.push_back(l);
    }
    return true;
  });
  return added;
}

std::string Document::undo_label() const { return can_undo() ? steps_[cursor_ - 1].label : std::string(); }
std::string Document::redo_label() const { return can_redo() ? steps_[cursor_].label : std::string(); }

bool Document::undo() {
  if (!can_undo()) return false;
  merge_open_ = false;
  --cursor_;
  graph_ = steps_[cursor_].before;
  revision_ = cursor_ == 0 ? base_revision_ : step_revisions_[cursor_ - 1];
  return true;
}

bool Document::redo() {
  if (!can_redo()) return false;
  merge_open_ = false;
  graph_ = steps_[cursor_].after;
  revision_ = step_revisions_[cursor_];
  ++cursor_;
  return true;
}

std::string Document::text() const { return serialize_material(graph_); }

bool Document::save(std::string* error) {
  if (path_.empty()) {
    if (error) *error = "the material has no file yet: use save as";
    return false;
  }
  return save_as(path_, error);
}

bool Document::save_as(const fs::path& path, std::string* error) {
  fs::path abs = fs::absolute(path).lexically_normal();
  Graph g = graph_;
  if (abs.parent_path() != fs::absolute(g.base_dir).lexically_normal()) rebase_textures(g, abs.parent_path());
  if (!save_material(g, abs, error)) return false;
  bool moved = abs != path_;
  if (moved && !path_.empty()) discard_recovery();
  graph_.base_dir = g.base_dir;
  if (graph_.texture_root) graph_.texture_root = library_root(g.base_dir);  // the library it now lies in
  // The rebased paths are what the file says; the history is rebased the same way, so that undoing past the
  // save still names the same files (each step's relative paths from the old folder, now from the new one).
  for (auto& n : graph_.nodes) n.params = g.find(n.id)->params;
  for (auto& s : steps_) {
    for (Graph* h : {&s.before, &s.after})
      if (h->base_dir != g.base_dir) rebase_textures(*h, g.base_dir);
  }
  path_ = abs;
  saved_revision_ = revision_;
  discard_recovery();
  return true;
}

fs::path Document::recovery_dir() {
  if (const char* d = std::getenv("RELIEF_RECOVERY_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_STATE_HOME"); d && *d) return fs::path(d) / "relief" / "recovery";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".local" / "state" / "relief" / "recovery";
  return fs::temp_directory_path() / "relief-recovery";
}

fs::path Document::recovery_path(const fs::path& material) {
  std::string key = material.empty() ? std::string("untitled") : fs::absolute(material).lexically_normal().string();
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(key)));
  std::string stem = material.empty() ? "untitled" : material.stem().string();
  return recovery_dir() / (stem + "-" + hex + ".recovery.json");
}

bool Document::write_recovery(std::string* error) {
  nlohmann::json j;
  j["relief_recovery"] = 1;
  j["material"] = path_.string();
  j["base_dir"] = graph_.base_dir.string();
  j["text"] = text();
  std::error_code ec;
  fs::create_directories(recovery_dir(), ec);
  return write_file_atomic(recovery_path(path_), j.dump(1) + "\n", error);
}

void Document::discard_recovery() const {
  std::error_code ec;
  fs::remove(recovery_path(path_), ec);
}

std::optional<Document::Recovery> Document::find_recovery(const fs::path& material) {
  fs::path file = recovery_path(material);
  std::string content;
  if (!read_file(file, &content, nullptr)) return std::nullopt;
  nlohmann::json j = nlohmann::json::parse(content, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("text") || !j["text"].is_string()) return std::nullopt;
  Recovery r{file, material, j["text"].get<std::string>()};
  if (!material.empty()) {
    std::string on_disk;
    if (read_file(material, &on_disk, nullptr) && on_disk == r.text) return std::nullopt;  // nothing was lost
  }
  return r;
}

}  // namespace relief
