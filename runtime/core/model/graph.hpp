// The material graph: nodes with stable integer ids, typed links between ports, parameter values.
// Free of UI and GL. Ids are integers so that no user text ever reaches generated code.
#pragma once
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/model/types.hpp"

namespace relief {

// One branch of a per-pixel dispatch node (type "dispatch"): a parallax stage with its own settings, run where
// the view is within `max_angle` degrees of the normal (V.z >= cos(max_angle)), and the pixel sees at least
// `min_texels` texels when that is set, and no earlier branch took it. Footprint branches come first; the last
// branch has no limit (NaN) and takes every remaining (more grazing) view.
struct Branch {
  double max_angle = std::numeric_limits<double>::quiet_NaN();  // degrees from the normal; NaN: no limit (last)
  std::string method;                   // a parallax stage id
  std::map<std::string, Value> params;  // that stage's own parameters set here (others take the default)
  // Texels of the height map per screen pixel (sqrt |det| of the texel coordinates' screen Jacobian) at or above which
  // the branch serves a pixel: minified pixels. NaN: any footprint. A pixel takes the first branch whose conditions
  // hold.
  double min_texels = std::numeric_limits<double>::quiet_NaN();
  bool operator==(const Branch& o) const {
    auto same = [](double a, double b) { return a == b || (a != a && b != b); };
    return method == o.method && params == o.params && same(max_angle, o.max_angle) && same(min_texels, o.min_texels);
  }
};

struct Node {
  int id = 0;
  std::string type;                    // registry id
  std::string label;                   // free text shown in the editor; never reaches GLSL
  double x = 0.0, y = 0.0;             // editor canvas position
  std::map<std::string, Value> params; // only the values set in the file (others take the default)
  std::vector<Branch> branches;        // dispatch nodes only: the per-pixel branches, steepest first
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
  // The user stage files the material was saved with, by node type: where the file was (relative to the material's
  // folder when inside it) and its content_hash. Read from the file's "stages"; written again for the user stages its
  // nodes use (serialize_material), so a stage that is missing or changed since is reported as such (validate).
  struct StageRecord {
    std::string file, hash;
  };
  std::map<std::string, StageRecord> stages;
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
