#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "cli/cli.hpp"
#include "core/model/graph_edit.hpp"
#include "core/codegen/codegen.hpp"
#include "export/package.hpp"
#include "core/codegen/glsl_check.hpp"
#include "core/model/material_io.hpp"
#include "core/model/registry.hpp"
#include "core/util/suggest.hpp"
#include "core/model/validate.hpp"
#include "gl/context.hpp"
#include "gl/renderer.hpp"
#include "io/image_io.hpp"
#include "io/scene_io.hpp"

namespace relief::cli {

namespace fs = std::filesystem;

bool Args::has(const std::string& f) const {
  for (const auto& x : flags)
    if (x == f) return true;
  return false;
}

std::optional<std::string> Args::get(const std::string& o) const {
  auto it = options.find(o);
  if (it == options.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

bool parse_args(const std::vector<std::string>& argv, const std::vector<std::string>& valued, Args* out,
                std::string* error) {
  out->valued = valued;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string name = a, value;
      bool inline_value = false;
      if (auto eq = a.find('='); eq != std::string::npos && a.rfind("--", 0) == 0) {
        name = a.substr(0, eq);
        value = a.substr(eq + 1);
        inline_value = true;
      }
      bool takes = std::find(valued.begin(), valued.end(), name) != valued.end();
      if (takes) {
        if (!inline_value) {
          if (i + 1 >= argv.size()) {
            *error = name + " needs a value";
            return false;
          }
          value = argv[++i];
        }
        out->options[name].push_back(value);
      } else {
        out->flags.push_back(a);
      }
    } else {
      out->positional.push_back(a);
    }
  }
  return true;
}

std::string shell_quote(const std::string& s) {
  bool safe = !s.empty();
  for (unsigned char c : s) safe = safe && (std::isalnum(c) || std::strchr("_./:=@%+,-", c));
  if (safe) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool parse_number(const std::string& s, double* v) {
  try {
    size_t n = 0;
    *v = std::stod(s, &n);
    return n == s.size() && std::isfinite(*v);
  } catch (...) {
    return false;
  }
}

bool read_size(const Args& a, const char* command, int max, int* w, int* h) {
  auto s = a.get("--size");
  if (!s) return true;
  int pw = 0, ph = 0;
  char x = 0;
  std::istringstream in(*s);
  if (!(in >> pw >> x >> ph) || x != 'x' || pw < 1 || ph < 1 || pw > max || ph > max || !in.eof()) {
    std::fprintf(stderr, "relief %s: --size %s: expected WxH with 1..%d, e.g. 1280x720\n", command, s->c_str(), max);
    return false;
  }
  *w = pw;
  *h = ph;
  return true;
}

bool read_numbers(const Args& a, const char* command, std::initializer_list<NumberOption> options) {
  for (const auto& o : options)
    if (auto v = a.get(o.name)) {
      if (!parse_number(*v, o.value) || *o.value < o.lo || *o.value > o.hi || (o.whole && *o.value != std::floor(*o.value))) {
        std::fprintf(stderr, "relief %s: %s %s: expected a %s in [%g, %g]\n", command, o.name, v->c_str(),
                     o.whole ? "whole number" : "number", o.lo, o.hi);
        return false;
      }
    }
  return true;
}

bool known_flags(const Args& a, const std::vector<std::string>& allowed, const char* cmd) {
  for (const auto& f : a.flags)
    if (std::find(allowed.begin(), allowed.end(), f) == allowed.end()) {
      std::vector<std::string> known = allowed;
      known.insert(known.end(), a.valued.begin(), a.valued.end());
      std::fprintf(stderr, "relief %s: unknown option '%s'%s (relief %s --help)\n", cmd, f.c_str(),
                   did_you_mean(f, known).c_str(), cmd);
      return false;
    }
  return true;
}

namespace {

void print_diagnostics(const Diagnostics& ds) {
  for (const auto& d : ds) std::fprintf(stderr, "%s\n", format(d).c_str());
}

}  // namespace

int exit_code_for(const Diagnostics& ds) {
  bool other = false, unreadable = false;
  for (const auto& d : ds) {
    if (d.severity != Diagnostic::Severity::Error) continue;
    if (d.code == "missing-texture" || d.code == "bad-file") unreadable = true;
    else other = true;
  }
  return other ? kInvalidMaterial : unreadable ? kIoError : kOk;
}

int load_graph(const std::optional<std::string>& path, Graph* g, std::string* label, bool check) {
  LoadResult r = path ? load_material(*path) : load_default_material();
  *label = path ? *path : "<embedded default>";
  print_diagnostics(r.diagnostics);
  if (!r.graph || has_errors(r.diagnostics)) {
    if (path && !fs::is_regular_file(*path)) return kIoError;  // missing, a folder, unreadable
    return kInvalidMaterial;
  }
  if (check) {
    Diagnostics ds = validate(*r.graph, *label);
    print_diagnostics(ds);
    if (int rc = exit_code_for(ds)) return rc;
  }
  warn_quantised_heights(*r.graph, *label);
  *g = std::move(*r.graph);
  return kOk;
}

void warn_quantised_heights(const Graph& g, const std::string& label) {
  // A height map with few levels (8 bits, or lossy JPEG) terraces at grazing angles: say so, once per file.
  std::set<std::string> files;
  for (const auto& q : quantised_height_warnings(g))
    if (files.insert(q.file).second)
      std::fprintf(stderr, "%s: warning: node %d (texture): %s\n", label.c_str(), q.node, q.warning.c_str());
}

namespace {

// Replaces the material's parallax (or displacement) stage with another such stage type (--method).
bool override_method(Graph& g, const std::string& id, std::string* error) {
  const Registry& reg = Registry::instance();
  auto swappable = [](const NodeType* t) { return t && t->single_stage(); };
  const NodeType* t = reg.find(id);
  if (!swappable(t)) {
    std::string list;
    std::vector<std::string> ids;
    for (const auto& nt : reg.types())
      if (swappable(nt.get())) {
        list += (list.empty() ? "" : ", ") + nt->id;
        ids.push_back(nt->id);
      }
    *error = "--method " + id + ": not a parallax stage" + did_you_mean(id, ids) + " (one of: " + list + ")";
    return false;
  }
  bool found = false;
  for (Node& n : g.nodes) {
    if (!swappable(reg.find(n.type))) continue;
    found = true;
    // Keeps the parameters both stages share (depth, steps); drops the others.
    swap_node_type(g, n.id, id);
  }
  if (!found) *error = "--method " + id + ": the material has no parallax stage to replace";
  return found;
}

const char* kRenderHelp = R"(Usage: relief render [MATERIAL] [-o OUT.png] [options]

Renders MATERIAL (the embedded default when none is given) headlessly through EGL to a PNG.

Options:
  -o, --output FILE     PNG to write (default: render.png)
  --size WxH            image size in pixels (default 1024x768)
  --mesh KIND           plane, sphere, cube or torus (default plane)
  --view-angle DEG      camera angle from the surface normal (+z), 0..179 (default 60)
  --azimuth DEG         camera azimuth from +u toward +v (default -90: looking along +v)
  --distance D          camera distance from the centre (default 2.3)
  --fov DEG             vertical field of view, 1..150 (default 45)
  --method ID           replace the material's parallax stage with stage ID (relief methods lists them)
  --samples N           MSAA samples, 1..16 (default 4)
  --scene S.gltf        draw the material on every mesh of a glTF 2.0 scene (.gltf or .glb) instead of --mesh,
                        seen through its camera (docs/SCENES.md)
  --camera NAME         the scene's camera to look through (default: the first; a framing camera when the scene
                        has none). Without --size the image takes the camera's aspect ratio, 1024 pixels wide.
)";

}  // namespace

int cmd_render(const Args& a, const std::vector<std::string>&) {
  std::string err;
  if (a.positional.size() > 1) {
    std::fprintf(stderr, "relief render: one material at most\n");
    return kUsage;
  }
  gl::RenderOptions opt;
  std::string out = a.get("-o").value_or(a.get("--output").value_or("render.png"));
  if (!read_size(a, "render", 16384, &opt.width, &opt.height)) return kUsage;
  if (auto m = a.get("--mesh")) {
    auto k = mesh_kind_from_string(*m);
    if (!k) {
      std::fprintf(stderr, "relief render: --mesh %s: expected plane, sphere, cube or torus\n", m->c_str());
      return kUsage;
    }
    opt.mesh = *k;
  }
  struct NumOpt { const char* name; float* dst; double lo, hi; };
  double samples = opt.samples;
  float samples_f = 0;
  NumOpt nums[] = {{"--view-angle", &opt.camera.view_angle_deg, 0, 179},
                   {"--azimuth", &opt.camera.azimuth_deg, -360, 360},
                   {"--distance", &opt.camera.distance, 0.1, 100},
                   {"--fov", &opt.camera.fov_deg, 1, 150},
                   {"--samples", &samples_f, 1, 16}};
  for (const auto& n : nums) {
    if (auto v = a.get(n.name)) {
      double d = 0;
      if (!parse_number(*v, &d) || d < n.lo || d > n.hi) {
        std::fprintf(stderr, "relief render: %s %s: expected a number in [%g, %g]\n", n.name, v->c_str(), n.lo, n.hi);
        return kUsage;
      }
      *n.dst = static_cast<float>(d);
    }
  }
  if (a.get("--samples")) samples = samples_f;
  opt.samples = static_cast<int>(samples);
  std::optional<Scene> scene;
  std::optional<SceneCamera> camera;
  if (auto sp = a.get("--scene")) {
    for (const char* o : {"--mesh", "--view-angle", "--azimuth", "--distance", "--fov"})
      if (a.get(o)) {
        std::fprintf(stderr, "relief render: %s places the orbit camera or picks a built-in mesh; with --scene, pick one of "
                             "the scene's cameras with --camera\n", o);
        return kUsage;
      }
    scene.emplace();
    if (!load_scene(*sp, &*scene, &err)) {
      std::fprintf(stderr, "relief render: %s\n", err.c_str());
      return kIoError;
    }
    for (const auto& w : scene->warnings) std::fprintf(stderr, "relief render: %s: %s\n", sp->c_str(), w.c_str());
    std::string name = a.get("--camera").value_or("");
    camera = scene->camera(name);
    if (!camera) {
      std::fprintf(stderr, "relief render: %s: no camera named \"%s\"; it has %s\n", sp->c_str(), name.c_str(),
                   scene->camera_names().c_str());
      return kUsage;
    }
    if (!a.get("--size") && camera->aspect) opt.height = std::clamp(int(std::lround(opt.width / *camera->aspect)), 1, 16384);
    opt.scene = &*scene;
    gl::use_scene_camera(opt, *camera);
  } else if (a.get("--camera")) {
    std::fprintf(stderr, "relief render: --camera picks one of a scene's cameras: give the scene with --scene\n");
    return kUsage;
  }

  Graph g;
  std::string label;
  std::optional<std::string> path;
  if (!a.positional.empty()) path = a.positional[0];
  if (int rc = load_graph(path, &g, &label)) return rc;
  if (auto m = a.get("--method")) {
    if (!override_method(g, *m, &err)) {
      std::fprintf(stderr, "relief render: %s\n", err.c_str());
      return kUsage;
    }
  }
  auto ctx = gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief render: %s\n", err.c_str());
    return kNoGpuContext;
  }
  gl::Renderer renderer([](const fs::path& p, std::string* e) { return load_image(p, e); });
  if (!renderer.set_material(g, label, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return err.find("node") != std::string::npos && err.find("texture") != std::string::npos ? kIoError : kShaderError;
  }
  Image img;
  if (!renderer.render(opt, &img, &err)) {
    std::fprintf(stderr, "relief render: %s\n", err.c_str());
    return kShaderError;
  }
  gl::composite_over(img, opt.background);
  if (!save_png(out, img, &err)) {
    std::fprintf(stderr, "relief render: %s\n", err.c_str());
    return kIoError;
  }
  if (scene) {
    std::printf("rendered %s -> %s (%dx%d, scene %s: %zu draws, %ld triangles, camera \"%s\") on %s\n", label.c_str(),
                fs::absolute(out).lexically_normal().c_str(), opt.width, opt.height, scene->file.c_str(), scene->draws.size(),
                scene->triangles(), camera->name.c_str(), ctx->renderer().c_str());
    return kOk;
  }
  std::printf("rendered %s -> %s (%dx%d, %s, view %.0f deg, azimuth %.0f deg) on %s\n", label.c_str(),
              fs::absolute(out).lexically_normal().c_str(), opt.width, opt.height, std::string(to_string(opt.mesh)).c_str(),
              opt.camera.view_angle_deg, opt.camera.azimuth_deg, ctx->renderer().c_str());
  return kOk;
}

const char* kValidateHelp =
    "Usage: relief validate MATERIAL\n\n"
    "Checks the material file, its graph and the shaders it generates (glslang, every target).\n"
    "Prints `file: node N (type) port P: message` for each problem; exits 0 when valid, 1 when not.\n";

int cmd_validate(const Args& a, const std::vector<std::string>&) {
  std::string err;
  if (a.positional.size() != 1) {
    std::fprintf(stderr, "Usage: relief validate MATERIAL\n");
    return kUsage;
  }
  Graph g;
  std::string label;
  if (int rc = load_graph(a.positional[0], &g, &label)) return rc;
  int rc = kOk;
  for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    CodegenResult gen = generate(g, t, label);
    if (!gen.shader) {
      print_diagnostics(gen.diagnostics);
      return kInvalidMaterial;
    }
    ShaderCheck check = check_shader(*gen.shader);
    for (const auto& d : check.diagnostics)
      std::fprintf(stderr, "%s: %s: %s", label.c_str(), std::string(to_string(t)).c_str(),
                   format_with_context(d, *gen.shader).c_str());
    if (!check.ok) rc = kShaderError;
  }
  if (rc == kOk)
    std::printf("%s: valid (%zu nodes, %zu generate code; glsl450, gles300 and spirv pass glslang)\n", label.c_str(),
                g.nodes.size(), reachable_post_order(g).size());
  return rc;
}

const char* kExportUsage =
    "Usage: relief export [MATERIAL] -o DIR [--target all|glsl450,gles300,spirv,hlsl,threejs] [--name BASE] [--no-cache]\n";
const char* kExportHelp =
    "Usage: relief export [MATERIAL] -o DIR [--target all|glsl450,gles300,spirv,hlsl,threejs] [--name BASE] [--no-cache]\n\n"
    "Writes a self-contained package into DIR (docs/EXPORT.md): one folder per target with BASE.vert and BASE.frag\n"
    "(plus .spv for spirv, .hlsl for hlsl, BASE.js for threejs), the displacement-only include BASE_displace.glsl\n"
    "and a shadow caster (BASE_shadow.vert/.frag) per GLSL target, the material's textures in textures/, every\n"
    "baked structure as an EXR file in baked/, and the manifest BASE.json: bindings, formats, conventions and the\n"
    "reference scene of relief render. Every shader is checked with glslang first; nothing is written if one\n"
    "fails. The folder works wherever it is moved. --target takes a comma-separated list (default all). BASE\n"
    "defaults to \"material\". With no MATERIAL, exports the embedded default.\n";

int cmd_export(const Args& a, const std::vector<std::string>&) {
  std::string err;
  auto dir = a.get("-o") ? a.get("-o") : a.get("--output");
  if (a.positional.size() > 1 || !dir) {
    std::fputs(kExportUsage, stderr);
    return kUsage;
  }
  PackageOptions po;
  std::string target = a.get("--target").value_or("all");
  if (target != "all") {
    po.targets.clear();
    std::stringstream in(target);
    std::string t;
    while (std::getline(in, t, ',')) {
      auto pt = package_target_from_string(t);
      if (!pt) {
        std::fprintf(stderr, "relief export: --target %s: expected all or a comma-separated list of glsl450, gles300, spirv, hlsl, threejs\n",
                     t.c_str());
        return kUsage;
      }
      if (std::find(po.targets.begin(), po.targets.end(), *pt) == po.targets.end()) po.targets.push_back(*pt);
    }
    if (po.targets.empty()) {
      std::fprintf(stderr, "relief export: --target: name at least one target\n");
      return kUsage;
    }
  }
  po.basename = a.get("--name").value_or("material");
  po.use_bake_cache = !a.has("--no-cache");
  for (char c : po.basename)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') {
      std::fprintf(stderr, "relief export: --name %s: use letters, digits, '_', '-' and '.'\n", po.basename.c_str());
      return kUsage;
    }
  Graph g;
  std::string label;
  std::optional<std::string> path;
  if (!a.positional.empty()) path = a.positional[0];
  if (int rc = load_graph(path, &g, &label)) return rc;
  PackageResult r = export_package(g, label, *dir, po);
  print_diagnostics(r.diagnostics);
  for (const auto& e : r.errors) std::fprintf(stderr, "%s\n", e.c_str());  // each names its file
  if (!r.ok) {
    if (has_errors(r.diagnostics)) return kInvalidMaterial;
    return r.io_error ? kIoError : kShaderError;
  }
  for (const auto& n : r.notes) std::printf("%s\n", n.c_str());
  for (const auto& f : r.files) std::printf("wrote %s\n", f.c_str());
  return kOk;
}

namespace {
std::string value_text(const Value& v) {
  switch (v.kind) {
    case ParamKind::Enum: return v.str;
    case ParamKind::Texture: return "\"" + v.str + "\"";
    case ParamKind::Bool: return v.num[0] != 0 ? "true" : "false";
    case ParamKind::Int: return std::to_string(static_cast<long long>(v.num[0]));
    default: {
      std::string s;
      int n = component_count(v.kind);
      char buf[32];
      for (int i = 0; i < n; ++i) {
        std::snprintf(buf, sizeof buf, "%g", v.num[i]);
        s += (i ? ", " : "") + std::string(buf);
      }
      return n > 1 ? "(" + s + ")" : s;
    }
  }
}

// Text inside a quoted dot string. `record`: inside a record label (shape=record), where braces, bars and angle
// brackets are the label's own syntax and must be escaped too.
std::string dot_escape(const std::string& s, bool record = false) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\' || (record && (c == '{' || c == '}' || c == '|' || c == '<' || c == '>'))) o += '\\';
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o += c;
  }
  return o;
}
}  // namespace

const char* kGraphHelp =
    "Usage: relief graph MATERIAL [--dot]\n\nPrints the nodes (reachable ones marked *), their parameters "
    "and links; --dot prints Graphviz dot.\n";

int cmd_graph(const Args& a, const std::vector<std::string>&) {
  std::string err;
  if (a.positional.size() != 1) {
    std::fprintf(stderr, "Usage: relief graph MATERIAL [--dot]\n");
    return kUsage;
  }
  Graph g;
  std::string label;
  if (int rc = load_graph(a.positional[0], &g, &label, false)) return rc;
  std::vector<int> order = reachable_post_order(g);
  auto reachable = [&](int id) { return std::find(order.begin(), order.end(), id) != order.end(); };
  const Registry& reg = Registry::instance();
  if (a.has("--dot")) {
    std::printf("digraph material {\n  rankdir=LR;\n  node [shape=record, fontname=\"Helvetica\"];\n");
    for (const Node& n : g.nodes) {
      std::string params;
      if (const NodeType* t = reg.find(n.type))
        for (const auto& p : t->params)
          if (const Value* v = g.param(n, p.name)) params += "\\l" + dot_escape(p.name + " = " + value_text(*v), true);
      std::printf("  n%d [label=\"{%d: %s%s%s\\l}\"%s];\n", n.id, n.id, dot_escape(n.type, true).c_str(),
                  n.label.empty() ? "" : (" (" + dot_escape(n.label, true) + ")").c_str(), params.c_str(),
                  reachable(n.id) ? "" : ", style=dashed");
    }
    for (const Link& l : g.links)
      std::printf("  n%d -> n%d [label=\"%s -> %s\"];\n", l.from.node, l.to.node, dot_escape(l.from.port).c_str(),
                  dot_escape(l.to.port).c_str());
    std::printf("}\n");
    return kOk;
  }
  std::printf("%s: %s (%zu nodes, %zu links; * = generates code)\n", label.c_str(), g.name.c_str(), g.nodes.size(),
              g.links.size());
  for (const Node& n : g.nodes) {
    std::printf("%s %3d %-20s%s\n", reachable(n.id) ? "*" : " ", n.id, n.type.c_str(),
                n.label.empty() ? "" : ("  \"" + n.label + "\"").c_str());
    if (const NodeType* t = reg.find(n.type))
      for (const auto& p : t->params)
        if (const Value* v = g.param(n, p.name))
          std::printf("        %-12s = %s%s\n", p.name.c_str(), value_text(*v).c_str(), n.params.count(p.name) ? "" : "  (default)");
  }
  for (const Link& l : g.links)
    std::printf("  %d.%s -> %d.%s\n", l.from.node, l.from.port.c_str(), l.to.node, l.to.port.c_str());
  return kOk;
}

const char* kMethodsHelp =
    "Usage: relief methods\n\nLists every node type from the registry: ports, parameters (kind, default, "
    "range, live or structural), cost model and known failure mode; for stages declared in a file, the "
    "file (user stages from --stages DIR are marked `user stage`).\n";

int cmd_methods(const Args&, const std::vector<std::string>&) {
  for (const auto& t : Registry::instance().types()) {
    std::printf("%s  [%s]  %s\n  %s\n", t->id.c_str(), std::string(to_string(t->family)).c_str(), t->title.c_str(),
                t->doc.c_str());
    if (!t->source.empty()) std::printf("  %s: %s\n", t->user ? "user stage" : "stage file", t->source.c_str());
    for (const auto& p : t->inputs)
      std::printf("  in  %-10s %-11s %s%s\n", p.name.c_str(), std::string(to_string(p.type)).c_str(),
                  p.required ? "(required) " : "", p.doc.c_str());
    for (const auto& p : t->outputs)
      std::printf("  out %-10s %-11s %s\n", p.name.c_str(), std::string(to_string(p.type)).c_str(), p.doc.c_str());
    for (const auto& p : t->params) {
      std::string range;
      if (p.kind == ParamKind::Enum) {
        for (const auto& c : p.choices) range += (range.empty() ? "" : "|") + c;
      } else if (component_count(p.kind) > 0 && p.kind != ParamKind::Bool) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "[%g, %g]", p.min, p.max);
        range = buf;
      }
      std::string doc = p.doc;
      if (p.live && p.literal_at) doc += " [" + glsl_float(*p.literal_at) + " is compiled in: a change to or from it rebuilds]";
      std::printf("  param %-10s %-7s default %-14s %-16s %-10s %s\n", p.name.c_str(), std::string(to_string(p.kind)).c_str(),
                  value_text(p.def).c_str(), range.c_str(), p.live ? "live" : "structural", doc.c_str());
    }
    std::printf("  cost: %s\n  fails: %s\n\n", t->cost.c_str(), t->failure_mode.c_str());
  }
  return kOk;
}

Command render_command() {
  return {"render",
          "  render [MATERIAL] -o OUT.png   render a material headlessly (the embedded default when none is given)\n",
          kRenderHelp,
          {"-o", "--output", "--size", "--mesh", "--view-angle", "--azimuth", "--distance", "--fov", "--method", "--samples",
           "--scene", "--camera"},
          {},
          cmd_render};
}

Command validate_command() {
  return {"validate", "  validate MATERIAL              check a material; prints one line per problem\n", kValidateHelp, {}, {},
          cmd_validate};
}

Command export_command() {
  return {"export",
          "  export [MATERIAL] -o DIR       a self-contained package: shaders for glsl450, gles300, spirv, hlsl, threejs,\n"
          "                                 textures, bakes and the manifest (docs/EXPORT.md)\n",
          kExportHelp, {"-o", "--output", "--target", "--name"}, {"--no-cache"}, cmd_export};
}

Command graph_command() {
  return {"graph", "  graph MATERIAL [--dot]         print the graph (as text, or Graphviz dot)\n", kGraphHelp, {}, {"--dot"},
          cmd_graph};
}

Command methods_command() {
  return {"methods", "  methods                        list every node type with its parameters, cost and failure mode\n",
          kMethodsHelp, {}, {}, cmd_methods};
}

}  // namespace relief::cli
