// The material graph: nodes with stable integer ids, typed links between ports, parameter values.
// Free of UI and GL. Ids are integers so that no user text ever reaches generated code.
#pragma once
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace relief {

struct Node {
  int id = 0;
  std::string type;                    // registry id
  std::string label;                   // free text shown in the editor; never reaches GLSL
  double x = 0.0, y = 0.0;             // editor canvas position
  std::map<std::string, Value> params; // only the values set in the file (others take the default)
};

struct Endpoint {
  int node = 0;
  std::string port;
  bool operator==(const Endpoint& o) const { return node == o.node && port == o.port; }
};

struct Link {
  Endpoint from;  // an output port
  Endpoint to;    // an input port
  bool operator==(const Link& o) const { return from == o.from && to == o.to; }
};

struct Graph {
  std::string name;
  std::vector<Node> nodes;
  std::vector<Link> links;
  // Folder that texture paths are relative to (the material file's folder). Not saved.
  std::filesystem::path base_dir;
  // For a material read from a file (untrusted): texture paths must resolve inside this folder or inside
  // Relief's own assets folder; validation refuses others (docs/ROBUSTNESS.md). Unset: no restriction
  // (graphs built in code, the embedded default, --trust-paths). Not saved.
  std::optional<std::filesystem::path> texture_root;

  Node* find(int id);
  const Node* find(int id) const;
  int next_id() const;
  // The link feeding an input port, if any.
  const Link* link_into(const Endpoint& to) const;
  // The parameter's value: the node's own, else the registry default. Null if the type lacks it.
  const Value* param(const Node& n, const std::string& name) const;
  // The node of type "output" (the first, if several; validation reports duplicates).
  const Node* output() const;
  std::filesystem::path resolve(const std::string& texture_path) const;
  // Whether a texture path may be read under texture_root; *why says why not.
  bool texture_allowed(const std::string& texture_path, std::string* why) const;
};

}  // namespace relief
