#include "core/codegen/codegen.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "core/codegen/dialect.hpp"
#include "core/util/paths.hpp"
#include "core/stages/stage_decl.hpp"
#include "core/model/validate.hpp"

namespace relief {

std::string_view to_string(Target t) {
  switch (t) {
    case Target::GLSL450: return "glsl450";
    case Target::GLES300: return "gles300";
    case Target::Vulkan: return "spirv";
  }
  return "?";
}

std::optional<Target> target_from_string(std::string_view s) {
  if (s == "glsl450") return Target::GLSL450;
  if (s == "gles300") return Target::GLES300;
  if (s == "spirv" || s == "vulkan") return Target::Vulkan;
  return std::nullopt;
}

namespace {

// Text with a per-line origin.
struct Writer {
  StageCode code;
  void line(const std::string& s, LineOrigin o = {}) {
    // Multi-line strings keep one origin per line.
    std::istringstream in(s);
    std::string l;
    bool any = false;
    while (std::getline(in, l)) {
      code.text += l;
      code.text += '\n';
      code.lines.push_back(o);
      any = true;
    }
    if (!any) {
      code.text += '\n';
      code.lines.push_back(o);
    }
  }
  void append(const Writer& w) {
    code.text += w.code.text;
    code.lines.insert(code.lines.end(), w.code.lines.begin(), w.code.lines.end());
  }
};

// GLSL type of a parameter's uniform: the kind's name for the numeric kinds ("float", "vec3", ...).
std::string param_glsl_type(ParamKind k) { return component_count(k) > 0 ? std::string(to_string(k)) : ""; }

// Requirement closure: what each need implies.
unsigned close_needs(unsigned n) {
  if (n & kNeedLightTS) n |= kNeedLight | kNeedTangent;
  if (n & kNeedViewTS) n |= kNeedTangent | kNeedViewWS;
  if (n & kNeedViewWS) n |= kNeedPosition | kNeedNormal;
  if (n & kNeedTangent) n |= kNeedNormal;
  if (n & kNeedUVDerivs) n |= kNeedUV;
  return n;
}

class Generator;

// The one naming rule for node outputs: value ports are variables, height fields are functions,
// samplers are uniforms. Built from the node id and registry port names only.
std::string output_name(int node, const PortDesc& p) {
  std::string id = std::to_string(node);
  if (p.type == PortType::HeightField) return "relief_height_n" + id;
  if (p.type == PortType::Sampler2D || p.type == PortType::Sampler3D) return "t_n" + id;
  return "n" + id + "_" + p.name;
}

class NodeEmitter final : public EmitContext {
 public:
  NodeEmitter(Generator& gen, const Node& node, const NodeType& type) : gen_(gen), node_(node), type_(type) {}
  int node_id() const override { return node_.id; }
  std::string in(const std::string& port) override;
  bool connected(const std::string& port) const override;
  std::string out(const std::string& port) override;
  bool used(const std::string& port) const override;
  std::string param(const std::string& name) override;
  const Value& value(const std::string& name) const override;
  const std::vector<Branch>& branches() const override { return node_.branches; }
  std::string sampler(PortType type, const std::string& texture_param) override;
  BakeRef bake(const std::string& kind, const std::string& field_port, int slices, bool packable) override;
  const HeightSource* height_source(const std::string& field_port) override;
  std::string displacement_depth(const std::string& field_port) override;
  std::optional<VertexUV> vertex_uv(const std::string& uv_port) override;
  bool vertex_field(const std::string& field_port) override;
  bool vertex_sampler(const std::string& port) override;
  bool dense_mesh(int resolution) override;
  void include_once(ShaderStage stage, const std::string& file) override;
  void include_instance(ShaderStage stage, const std::string& file, const std::map<std::string, std::string>& renames) override;
  bool file_mentions(const std::string& file, const std::string& name) override;
  std::string local(const std::string& base) const override { return base + "_n" + std::to_string(node_.id); }
  void line(ShaderStage stage, const std::string& code) override;
  void line_from(ShaderStage stage, const std::string& code, const std::string& file, int file_line) override;
  void global(ShaderStage stage, const std::string& code) override;
  void frag_output(const std::string& expr) override;
  void frag_depth(const std::string& expr) override;
  void require(unsigned needs) override;

 private:
  Generator& gen_;
  const Node& node_;
  const NodeType& type_;
};

class Generator {
 public:
  // What is assembled from the walk: a material's two shaders (preview), a stage's trace pass (trace), or a
  // displacement include for the host's own fragment shader (include). One walk; three assemblies.
  enum class Mode { Preview, Trace, Include };

  Generator(const Graph& g, Target t, std::string file, const CodegenOptions& o)
      : g_(g), target_(t), dialect_(Dialect::of(t)), file_(std::move(file)), opt_(o),
        mode_(o.trace_node >= 0 ? Mode::Trace : o.include_node >= 0 ? Mode::Include : Mode::Preview) {}
  int root() const { return mode_ == Mode::Trace ? opt_.trace_node : mode_ == Mode::Include ? opt_.include_node : -1; }

  CodegenResult run() {
    CodegenResult r;
    ValidateOptions vo;
    vo.check_textures = opt_.check_textures;
    r.diagnostics = validate(g_, file_, vo);
    if (has_errors(r.diagnostics)) return r;
    const Registry& reg = Registry::instance();
    if (root() >= 0) {
      const Node* tn = g_.find(root());
      const NodeType* tt = tn ? reg.find(tn->type) : nullptr;
      if (!tt || tt->family != Family::Parallax) {  // vertex displacement is family Displacement: no trace, no include
        Diagnostic d;
        d.code = "codegen";
        d.file = file_;
        d.node = root();
        d.message = mode_ == Mode::Trace ? "trace mode needs a parallax stage"
                            : "the displacement include needs a per-pixel parallax stage (not vertex displacement)";
        r.diagnostics.push_back(d);
        return r;
      }
    }
    order_ = reachable_post_order(g_, root());
    reachable_.insert(order_.begin(), order_.end());
    for (int id : order_) {
      const Node* n = g_.find(id);
      const NodeType* t = reg.find(n->type);
      needs_ |= t->needs;
      LineOrigin marker{id, {}, 0};
      out(ShaderStage::Fragment).body.line("    // node " + std::to_string(id) + ": " + t->id, marker);
      current_node_ = id;
      NodeEmitter e(*this, *n, *t);
      t->emit(e);
    }
    current_node_ = -1;
    if (mode_ == Mode::Trace) {
      std::string id = std::to_string(opt_.trace_node);
      out(ShaderStage::Fragment).body.line("    o_color = vec4(n" + id + "_uv, n" + id + "_depth, float(relief_fetch_count));");
      needs_ &= ~(kNeedLight | kNeedLightTS);  // no light in trace mode
    }
    if (mode_ == Mode::Include) emit_include_return();
    for (auto& d : diags_) r.diagnostics.push_back(d);
    if (has_errors(diags_)) return r;
    needs_ = close_needs(needs_);
    // Declaration order must not depend on the order emitters asked (C++ leaves argument evaluation
    // order open): walk order of the nodes, then the registry's order of their parameters.
    auto rank = [&](const UniformInfo& u) {
      size_t node_pos = std::find(order_.begin(), order_.end(), u.node) - order_.begin();
      const NodeType* t = reg.find(g_.find(u.node)->type);
      size_t param_pos = 0;
      while (param_pos < t->params.size() && t->params[param_pos].name != u.param) ++param_pos;
      return std::make_pair(node_pos, param_pos);
    };
    std::stable_sort(uniforms_.begin(), uniforms_.end(),
                     [&](const UniformInfo& a, const UniformInfo& b) { return rank(a) < rank(b); });
    GeneratedShader s;
    s.target = target_;
    s.needs = needs_;
    s.nodes = order_;
    s.writes_depth = writes_depth_;
    size_t before = diags_.size();
    switch (mode_) {
      case Mode::Preview: assemble_preview(s); break;
      case Mode::Trace: assemble_trace(s); break;
      case Mode::Include: assemble_include(s); break;
    }
    if (diags_.size() > before) {  // a shaders/ file went missing during assembly
      r.diagnostics.insert(r.diagnostics.end(), diags_.begin() + before, diags_.end());
      return r;
    }
    s.uniforms = scene_uniforms();
    s.uniforms.insert(s.uniforms.end(), uniforms_.begin(), uniforms_.end());
    s.samplers = samplers_;
    s.bakes = bakes_;
    if (displace_.stage >= 0) s.displacement = displace_;
    s.included_files = included_;
    r.shader = std::move(s);
    return r;
  }

  // --- used by NodeEmitter ---
  const Graph& graph() const { return g_; }
  Target target() const { return target_; }
  bool reachable(int id) const { return reachable_.count(id) > 0; }

  void error(const Node& n, const std::string& port, const std::string& msg) {
    Diagnostic d;
    d.code = "codegen";
    d.file = file_;
    d.node = n.id;
    d.node_type = n.type;
    d.port = port;
    d.message = msg;
    diags_.push_back(d);
  }

  std::string uniform(const Node& n, const ParamDesc& p, const Value& v) {
    std::string name = "u_n" + std::to_string(n.id) + "_" + p.name;
    for (const auto& u : uniforms_)
      if (u.name == name) return name;
    UniformInfo u;
    u.name = name;
    u.glsl_type = param_glsl_type(p.kind);
    u.node = n.id;
    u.param = p.name;
    u.value = v;
    u.def = p.def;
    u.min = p.min;
    u.max = p.max;
    uniforms_.push_back(u);
    return name;
  }

  std::string sampler(const Node& n, PortType type, const ParamDesc& p, const Value& v) {
    std::string name = "t_n" + std::to_string(n.id);  // output_name() of a sampler port
    for (const auto& s : samplers_)
      if (s.name == name) return name;
    SamplerInfo s;
    s.name = name;
    s.type = type;
    s.node = n.id;
    s.param = p.name;
    s.texture = v.str;
    s.resolved = g_.resolve(v.str);
    if (const Value* w = g_.param(n, "wrap")) s.wrap = w->str;
    s.binding = static_cast<int>(samplers_.size());
    samplers_.push_back(s);
    return name;
  }

  EmitContext::BakeRef bake(const Node& n, const std::string& kind, const std::string& field_port, int slices, bool packable) {
    const EmitContext::HeightSource* hs = height_source(n, field_port, "a baked " + kind);
    if (!hs) return {"t_invalid", "repeat", "vec2(1.0)", "vec2(0.0)"};
    std::string name = "b_n" + std::to_string(n.id) + "_" + kind;
    // The height node emitted its uniforms already (post-order): its tiling and offset.
    const BakeKind* bk = find_bake_kind(kind);
    bool volume = bk && bk->volume;
    EmitContext::BakeRef ref{name, hs->wrap, hs->tiling, hs->offset, packable && volume && opt_.pack_distance};
    // One bake per node, kind and slice count: a dispatch's two sphere branches with different slices get two.
    for (const auto& b : bakes_)
      if (b.stage == n.id && b.kind == kind && b.slices == slices) {
        ref.sampler = b.sampler;
        return ref;
      }
    for (const auto& s : samplers_)
      if (s.name == name) name += "_" + std::to_string(slices);
    ref.sampler = name;
    BakeInfo b;
    b.kind = kind;
    b.stage = n.id;
    b.height_node = hs->height_node;
    b.texture_node = hs->texture_node;
    b.sampler = name;
    b.wrap = ref.wrap;
    b.slices = slices;
    b.packed = ref.packed;
    SamplerInfo si;
    si.name = name;
    si.type = volume ? PortType::Sampler3D : PortType::Sampler2D;
    si.node = n.id;
    si.param = kind;
    si.texture = hs->file;
    si.resolved = g_.resolve(si.texture);
    si.wrap = b.wrap;
    si.binding = static_cast<int>(samplers_.size());
    si.bake = static_cast<int>(bakes_.size());
    samplers_.push_back(si);
    bakes_.push_back(b);
    return ref;
  }

  bool load_file(const std::string& rel, const Node& n, std::vector<std::string>* lines) {
    auto path = resource_dirs().shaders / rel;
    std::ifstream in(path);
    if (!in) {
      error(n, "", "shader file " + path.string() + " not found (is --shaders pointing at Relief's shaders/?)");
      return false;
    }
    std::string l;
    while (std::getline(in, l)) lines->push_back(l);
    if (std::find(included_.begin(), included_.end(), rel) == included_.end()) included_.push_back(rel);
    return true;
  }

  // The one way a shaders/ file's text enters a shader: its lines without the stage-file header, each with its
  // origin (the node it belongs to, -1 for the generator's helpers; the file and line).
  static void copy_lines(Writer& w, const std::vector<std::string>& lines, const std::string& rel, int owner) {
    int no = 0;
    for (const auto& l : lines)
      if (++no, !is_header_line(l)) w.line(l, {owner, rel, no});
  }
  void copy_file(Writer& w, const std::string& rel, int owner) {
    std::vector<std::string> lines;
    Node who;
    who.id = owner;
    if (const Node* n = g_.find(owner)) who = *n;
    if (load_file(rel, who, &lines)) copy_lines(w, lines, rel, owner);
  }

  void include_once(ShaderStage stage, const std::string& rel, const Node& n) {
    for (const auto& [f, id] : out(stage).shared_files)
      if (f == rel) return;
    out(stage).shared_files.push_back({rel, n.id});
  }

  void include_instance(ShaderStage stage, const std::string& rel, const std::map<std::string, std::string>& renames,
                        const Node& n) {
    std::vector<std::string> lines;
    if (!load_file(rel, n, &lines)) return;
    write_instance(out(stage).globals, rel, lines, renames, n);
    if (stage == ShaderStage::Fragment) instance_includes_[n.id].push_back({rel, renames, std::move(lines)});
  }

  bool file_mentions(const std::string& rel, const std::string& name, const Node& n) {
    std::vector<std::string> lines;
    if (!load_file(rel, n, &lines)) return false;
    for (const auto& l : lines)
      if (!is_header_line(l) && mentions(l, name)) return true;
    return false;
  }

  // A stage file with its macro renames around it: only the names the file uses are defined.
  void write_instance(Writer& w, const std::string& rel, const std::vector<std::string>& lines,
                      const std::map<std::string, std::string>& renames, const Node& n) {
    LineOrigin o{n.id, {}, 0};
    // Define only the names this file uses, so that the shader holds no trace of unused options.
    std::vector<std::pair<std::string, std::string>> used;
    for (const auto& [k, v] : renames)
      for (const auto& l : lines)
        if (!is_header_line(l) && mentions(l, k)) {  // a stage file's declaration is not code
          used.push_back({k, v});
          break;
        }
    w.line("// node " + std::to_string(n.id) + ": " + n.type + " (" + rel + ")", o);
    for (const auto& [k, v] : used) w.line("#define " + k + " " + v, o);
    copy_lines(w, lines, rel, n.id);
    for (const auto& [k, v] : used) w.line("#undef " + k, o);
  }

  // The height field behind a node's input, resolved once per (node, port): height node -> its map -> texture.
  const EmitContext::HeightSource* height_source(const Node& n, const std::string& field_port, const std::string& who) {
    auto key = std::make_pair(n.id, field_port);
    if (auto it = height_sources_.find(key); it != height_sources_.end()) return it->second ? &*it->second : nullptr;
    std::optional<EmitContext::HeightSource> hs;
    const Link* l = g_.link_into({n.id, field_port});
    const Node* h = l ? g_.find(l->from.node) : nullptr;
    const NodeType* ht = h ? Registry::instance().find(h->type) : nullptr;
    const Link* tl = ht && ht->family == Family::Height ? g_.link_into({h->id, "map"}) : nullptr;
    const Node* tex = tl ? g_.find(tl->from.node) : nullptr;
    const Value* file = tex ? g_.param(*tex, "file") : nullptr;
    if (!file || file->kind != ParamKind::Texture) {
      error(n, field_port, who + " needs this input linked from a height node fed by a texture node");
    } else {
      hs.emplace();
      std::string hid = std::to_string(h->id);
      hs->height_node = h->id;
      hs->texture_node = tex->id;
      hs->function = "relief_height_n" + hid;          // output_name() of the height node's field
      hs->sampler = "t_n" + std::to_string(tex->id);   // output_name() of the texture node's sampler
      hs->wrap = g_.param(*tex, "wrap") ? g_.param(*tex, "wrap")->str : "repeat";
      hs->tiling = "u_n" + hid + "_tiling";
      hs->offset = "u_n" + hid + "_offset";
      hs->scale = "u_n" + hid + "_scale";
      hs->bias = "u_n" + hid + "_bias";
      static const char* const kChannels[] = {"r", "g", "b", "a"};
      if (const Value* c = g_.param(*h, "channel"))
        for (int k = 0; k < 4; ++k)
          if (c->str == kChannels[k]) hs->channel = k;
      if (const Value* inv = g_.param(*h, "invert")) hs->invert = inv->num[0] != 0;
      hs->file = file->str;
    }
    auto& slot = height_sources_[key];
    slot = hs;
    return slot ? &*slot : nullptr;
  }

  std::string displacement_depth(const Node& n, const std::string& field_port) {
    const Link* l = g_.link_into({n.id, field_port});
    if (!l) return "";
    const Registry& reg = Registry::instance();
    for (int id : order_) {
      const Node* s = g_.find(id);
      const NodeType* t = s ? reg.find(s->type) : nullptr;
      if (!t || !t->displaces() || id == n.id) continue;
      const Link* sl = g_.link_into({id, "field"});
      const ParamDesc* p = t->param("depth");
      if (!sl || sl->from.node != l->from.node || !p) continue;
      const Value* v = g_.param(*s, "depth");
      return p->uniform_for(*v) ? uniform(*s, *p, *v) : glsl_literal(*v);
    }
    return "";
  }

  std::optional<EmitContext::VertexUV> vertex_uv(const Node& n, const std::string& uv_port) {
    const Link* ul = g_.link_into({n.id, uv_port});
    const Node* uvn = ul ? g_.find(ul->from.node) : nullptr;
    if (!ul) return EmitContext::VertexUV{"a_uv", "u_world_per_uv"};
    if (!uvn || uvn->type != "texcoord") {
      error(n, uv_port, "vertex displacement takes its uv unconnected or from a texcoord node (the vertex shader "
                        "evaluates it per vertex)");
      return std::nullopt;
    }
    std::string id = std::to_string(uvn->id);
    return EmitContext::VertexUV{"a_uv * u_n" + id + "_tiling + u_n" + id + "_offset",
                                 "(u_world_per_uv / sqrt(max(abs(u_n" + id + "_tiling.x * u_n" + id + "_tiling.y), 1e-12)))"};
  }

  // The height field behind `field_port`, callable in the vertex shader: its texture's sampler, math.glsl and the
  // height node's files as the fragment shader got them (the same text in both stages).
  bool vertex_field(const Node& n, const std::string& field_port) {
    const EmitContext::HeightSource* hs = height_source(n, field_port, "vertex displacement");
    if (!hs) return false;
    vertex_height_ = *hs;
    vertex_sampler(n, hs->sampler);
    const Node* h = g_.find(hs->height_node);
    if (auto it = instance_includes_.find(hs->height_node); h && it != instance_includes_.end())
      for (const auto& inc : it->second) write_instance(out(ShaderStage::Vertex).globals, inc.rel, inc.lines, inc.renames, *h);
    return true;
  }

  // A sampler the vertex shader reads, with math.glsl there.
  void vertex_sampler(const Node& n, const std::string& name) {
    if (std::find(vertex_samplers_.begin(), vertex_samplers_.end(), name) == vertex_samplers_.end()) vertex_samplers_.push_back(name);
    include_once(ShaderStage::Vertex, "common/math.glsl", n);
  }

  bool dense_mesh(const Node& n, int resolution) {
    if (displace_.stage >= 0) {
      error(n, "", "only one stage per material can displace vertices (node " + std::to_string(displace_.stage) +
                       " does already)");
      return false;
    }
    displace_ = {n.id, vertex_height_ ? vertex_height_->height_node : -1,
                 vertex_height_ ? vertex_height_->texture_node : -1, resolution};
    return true;
  }

  void body(ShaderStage stage, const std::string& code, const std::string& file = {}, int file_line = 0) {
    out(stage).body.line("    " + code, {current_node_, file, file_line});
  }
  void global(ShaderStage stage, const std::string& code) { out(stage).globals.line(code, {current_node_, {}, 0}); }
  void frag_output(const std::string& expr) { body(ShaderStage::Fragment, "o_color = " + expr + ";"); }
  void frag_depth(const std::string& expr) {
    body(ShaderStage::Fragment, "gl_FragDepth = " + expr + ";");
    writes_depth_ = true;
  }
  void require(unsigned n) { needs_ |= n; }

 private:
  // What the walk wrote to each shader stage: code in main, code at global scope, shared files.
  struct StageOut {
    Writer globals, body;
    std::vector<std::pair<std::string, int>> shared_files;  // file, node that asked first
  };
  StageOut& out(ShaderStage stage) { return out_[stage == ShaderStage::Vertex ? 0 : 1]; }
  const StageOut& out(ShaderStage stage) const { return out_[stage == ShaderStage::Vertex ? 0 : 1]; }

  // The first lines of either shader: the dialect's preamble and the generator's mark.
  void header(Writer& w) const {
    for (const auto& l : dialect_.preamble()) w.line(l);
    w.line("// Generated by Relief (target " + std::string(to_string(target_)) + "). Do not edit: regenerate.");
  }

  // Include mode: the tiling of the texcoord node feeding the stage's uv ("" when the stage reads the mesh's uv).
  std::string include_uv_scale() const {
    const Link* l = g_.link_into({opt_.include_node, "uv"});
    const Node* t = l ? g_.find(l->from.node) : nullptr;
    if (!t || t->type != "texcoord") return "";
    for (const auto& u : uniforms_)
      if (u.node == t->id && u.param == "tiling") return u.name;
    const Value* v = g_.param(*t, "tiling");
    return v ? glsl_literal(*v) : "";
  }

  // Include mode: the function's result, from the parallax node's outputs (docs/EXPORT.md).
  void emit_include_return() {
    const Node* n = g_.find(opt_.include_node);
    std::string id = std::to_string(n->id), p = "n" + id + "_";
    auto uniform = [&](const char* param) {
      for (const auto& u : uniforms_)
        if (u.node == n->id && u.param == param) return u.name;
      auto it = n->params.find(param);
      return it != n->params.end() ? glsl_literal(it->second) : std::string(param == std::string("depth") ? "0.0" : "1.0");
    };
    auto on = [&](const char* param) {
      auto it = n->params.find(param);
      return it != n->params.end() && (it->second.kind == ParamKind::Enum ? it->second.str != "off" : it->second.num[0] != 0);
    };
    std::string depth = on("lod_fade") ? p + "faded_depth" : uniform("depth");
    out(ShaderStage::Fragment).body.line("    ReliefDisplacement relief_result;");
    out(ShaderStage::Fragment).body.line("    relief_result.uv = " + p + "uv;");
    out(ShaderStage::Fragment).body.line("    relief_result.depth = " + p + "depth;");
    // In the mesh's uv units: a texcoord node's tiling divided out (exact for the same tiling along u and v).
    std::string scale = include_uv_scale();
    out(ShaderStage::Fragment).body.line("    relief_result.offset = (" + p + "depth - (1.0 - " + uniform("reference_plane") + ")) * " + depth +
               " / max(relief_V_ts.z, RELIEF_MIN_VZ)" +
               (scale.empty() ? "" : " / max(0.5 * (abs(" + scale + ".x) + abs(" + scale + ".y)), 1e-20)") + ";");
    out(ShaderStage::Fragment).body.line("    relief_result.shadow = " + std::string(on("self_shadow") ? p + "shadow" : "1.0") + ";");
    out(ShaderStage::Fragment).body.line("    return relief_result;");
  }

  std::vector<UniformInfo> scene_uniforms() const {
    std::vector<UniformInfo> u;
    auto add = [&](const char* name, const char* type) {
      UniformInfo i;
      i.name = name;
      i.glsl_type = type;
      i.scene = true;
      u.push_back(i);
    };
    if (mode_ == Mode::Trace) {
      if (opt_.trace_given_rays) return u;  // each ray read from u_trace_rays
      add("u_trace_size", "vec2");
      add("u_trace_uv_offset", "vec2");
      add("u_trace_view", "vec3");
      add("u_trace_footprint", "vec4");
      return u;
    }
    add("u_model", "mat4");
    add("u_view_proj", "mat4");
    if (needs_ & kNeedNormal) add("u_normal_matrix", "mat3");
    if (needs_ & kNeedViewWS) add("u_camera_pos", "vec3");
    if (needs_ & kNeedLight) add("u_light_dir", "vec3");
    if (needs_ & kNeedDisplacement) add("u_world_per_uv", "float");
    return u;
  }

  // --- declarations, each through the target's dialect ---

  // Scene uniforms in set 0 (block ReliefScene), the material's in set 1 (block ReliefMaterial).
  void declare_uniforms(Writer& w, const std::vector<UniformInfo>& list, int set) const {
    std::vector<std::pair<std::string, std::string>> members;
    for (const auto& u : list) members.push_back({u.glsl_type, u.name});
    for (const auto& l : dialect_.uniforms(members, set, set == 0 ? kSceneBlockBinding : kMaterialBlockBinding,
                                           set == 0 ? "ReliefScene" : "ReliefMaterial"))
      w.line(l);
  }

  struct Varying { const char* name; const char* type; unsigned need; };
  std::vector<Varying> varyings() const {
    std::vector<Varying> v;
    if (needs_ & kNeedPosition) v.push_back({"v_pos_ws", "vec3", kNeedPosition});
    if (needs_ & kNeedNormal) v.push_back({"v_normal_ws", "vec3", kNeedNormal});
    if (needs_ & kNeedUV) v.push_back({"v_uv", "vec2", kNeedUV});
    if (needs_ & kNeedTangent) v.push_back({"v_tangent_ws", "vec4", kNeedTangent});
    return v;
  }

  void declare_varyings(Writer& w, const char* dir) const {
    int loc = 0;
    for (const auto& v : varyings()) w.line(dialect_.varying(loc++, dir, v.type, v.name));
  }

  void declare_sampler(Writer& w, const SamplerInfo& smp) const {
    w.line(dialect_.sampler(smp.binding, std::string(glsl_type(smp.type)), smp.name));
  }

  // The shared files a stage asked for, in order: for the fragment shader, math.glsl and frame.glsl first when the
  // frame needs them (the others build on them; `helpers` asks for both); they belong to the generator (-1).
  void shared_files(Writer& w, ShaderStage stage, bool helpers) {
    const auto& asked = out(stage).shared_files;
    auto was_asked = [&](const std::string& f) {
      for (const auto& [name, id] : asked)
        if (name == f) return true;
      return false;
    };
    std::vector<std::pair<std::string, int>> files;
    bool fragment = stage == ShaderStage::Fragment;
    if (was_asked("common/math.glsl") || (fragment && ((needs_ & kNeedNormal) || helpers))) files.push_back({"common/math.glsl", -1});
    if (was_asked("common/frame.glsl") || (fragment && ((needs_ & kNeedTangent) || helpers))) files.push_back({"common/frame.glsl", -1});
    for (const auto& entry : asked)
      if (entry.first != "common/math.glsl" && entry.first != "common/frame.glsl") files.push_back(entry);
    for (const auto& [rel, id] : files) copy_file(w, rel, id);
  }

  static bool mentions(const std::string& text, const std::string& name) {
    for (size_t p = text.find(name); p != std::string::npos; p = text.find(name, p + 1)) {
      auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
      bool before = p > 0 && ident(text[p - 1]), after = p + name.size() < text.size() && ident(text[p + name.size()]);
      if (!before && !after) return true;
    }
    return false;
  }

  // --- the preview: the material's vertex and fragment shaders ---

  // What the stages wrote to the vertex shader (vertex displacement): the material uniforms its code names (all of
  // them for SPIR-V: the fragment shader's block), its samplers, and its files and globals.
  void vertex_stage_code(Writer& w) {
    const StageOut& v = out(ShaderStage::Vertex);
    if (dialect_.uniform_blocks()) {
      declare_uniforms(w, uniforms_, 1);
    } else {
      std::vector<UniformInfo> mine;
      for (const auto& u : uniforms_)
        if ((vertex_height_ && u.node == vertex_height_->height_node) || mentions(v.body.code.text, u.name) ||
            mentions(v.globals.code.text, u.name))
          mine.push_back(u);
      declare_uniforms(w, mine, 1);
    }
    for (const auto& smp : samplers_)
      if (std::find(vertex_samplers_.begin(), vertex_samplers_.end(), smp.name) != vertex_samplers_.end()) declare_sampler(w, smp);
    if (v.shared_files.empty() && v.globals.code.lines.empty()) return;
    w.line("#define RELIEF_VERTEX_STAGE 1", {displace_.stage, {}, 0});
    shared_files(w, ShaderStage::Vertex, false);
    w.append(v.globals);
  }

  void assemble_preview(GeneratedShader& s) {
    Writer v;
    header(v);
    auto attr = [&](const char* name, const char* type, int loc) {
      v.line(dialect_.attribute(loc, type, name));
      s.attributes.push_back({name, type, loc});
    };
    attr("a_position", "vec3", kAttribPosition);
    if (needs_ & kNeedNormal) attr("a_normal", "vec3", kAttribNormal);
    if (needs_ & kNeedUV) attr("a_uv", "vec2", kAttribUV);
    if (needs_ & kNeedTangent) attr("a_tangent", "vec4", kAttribTangent);
    declare_uniforms(v, scene_uniforms(), 0);
    declare_varyings(v, "out");
    bool writes = !out(ShaderStage::Vertex).body.code.lines.empty();
    if (writes) vertex_stage_code(v);
    v.line("void main() {");
    v.line("    vec4 pos_ws = u_model * vec4(a_position, 1.0);");
    if (writes) v.append(out(ShaderStage::Vertex).body);
    if (needs_ & kNeedPosition) v.line("    v_pos_ws = pos_ws.xyz;");
    if (needs_ & kNeedNormal) v.line("    v_normal_ws = u_normal_matrix * a_normal;");
    if (needs_ & kNeedUV) v.line("    v_uv = a_uv;");
    if (needs_ & kNeedTangent) v.line("    v_tangent_ws = vec4(mat3(u_model) * a_tangent.xyz, a_tangent.w);");
    v.line("    gl_Position = u_view_proj * pos_ws;");
    v.line("}");
    s.vertex = std::move(v.code);

    Writer f;
    header(f);
    if (writes_depth_) f.line(dialect_.depth_convention());
    declare_varyings(f, "in");
    fragment_declarations(f, true, false, false);
    f.line("void main() {");
    // The builtins of main(), each only when some stage needs it.
    if (needs_ & kNeedUV) f.line("    vec2 relief_uv = v_uv;");
    if (needs_ & kNeedNormal) f.line("    vec3 relief_N = relief_safe_normalize(v_normal_ws, vec3(0.0, 0.0, 1.0));");
    if (needs_ & kNeedTangent) f.line("    mat3 relief_TBN = relief_tangent_frame(relief_N, v_tangent_ws);");
    if (needs_ & kNeedViewWS) f.line("    vec3 relief_V_ws = relief_safe_normalize(u_camera_pos - v_pos_ws, relief_N);");
    if (needs_ & kNeedViewTS) f.line("    vec3 relief_V_ts = relief_V_ws * relief_TBN;  // transpose(TBN) * V");
    if (needs_ & kNeedLight) f.line("    vec3 relief_L = relief_safe_normalize(u_light_dir, relief_N);");
    if (needs_ & kNeedLightTS) f.line("    vec3 relief_L_ts = relief_L * relief_TBN;");
    f.append(out(ShaderStage::Fragment).body);
    f.line("}");
    s.fragment = std::move(f.code);
  }

  // The fragment shader's uniforms (the scene's unless `scene` is off), samplers, colour output (unless an include),
  // shared files and the stages' globals.
  // `helpers`: math.glsl and frame.glsl whether or not a stage asked (an include: the host may build its frame with
  // frame.glsl; a trace of given rays sets math.glsl's gradients).
  void fragment_declarations(Writer& f, bool scene, bool include, bool helpers) {
    if (scene) declare_uniforms(f, scene_uniforms(), 0);
    declare_uniforms(f, uniforms_, 1);
    for (const auto& smp : samplers_) declare_sampler(f, smp);
    if (!include) f.line(dialect_.fragment_output("o_color"));
    shared_files(f, ShaderStage::Fragment, helpers);
    f.append(out(ShaderStage::Fragment).globals);
  }

  // --- the trace: one triangle over the viewport, pixel (i, j) one entry uv (CodegenOptions::trace_node) ---

  void assemble_trace(GeneratedShader& s) {
    Writer v;
    header(v);
    v.line("#define RELIEF_TRACE_MODE 1");
    v.line("void main() {");
    v.line("    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));");
    v.line("    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);");
    v.line("}");
    s.vertex = std::move(v.code);

    Writer f;
    header(f);
    f.line("#define RELIEF_TRACE_MODE 1");
    if (writes_depth_) f.line(dialect_.depth_convention());
    fragment_declarations(f, true, false, opt_.trace_given_rays);
    if (opt_.trace_given_rays) f.line(dialect_.sampler(int(samplers_.size()), "sampler2D", "u_trace_rays"));
    f.line("void main() {");
    if (opt_.trace_given_rays) {
      // Each pixel's own ray (CodegenOptions::trace_given_rays): entry uv, view vector and the uv's screen derivatives.
      f.line("    ivec2 relief_ray = ivec2(3 * int(gl_FragCoord.x), int(gl_FragCoord.y));");
      f.line("    vec2 relief_uv = texelFetch(u_trace_rays, relief_ray, 0).xy;");
      f.line("    vec4 relief_ray_duv = texelFetch(u_trace_rays, relief_ray + ivec2(2, 0), 0);");
      f.line("    relief_include_dx = relief_ray_duv.xy;");
      f.line("    relief_include_dy = relief_ray_duv.zw;");
      f.line("    relief_trace_footprint_dx = relief_ray_duv.xy;");
      f.line("    relief_trace_footprint_dy = relief_ray_duv.zw;");
      if (needs_ & kNeedViewTS) f.line("    vec3 relief_V_ts = texelFetch(u_trace_rays, relief_ray + ivec2(1, 0), 0).xyz;");
    } else {
      // The plane's frame: tangent space is world space; the view vector is the same for every pixel.
      f.line("    vec2 relief_uv = (floor(gl_FragCoord.xy) + 0.5) / u_trace_size + u_trace_uv_offset;");
      if (needs_ & kNeedViewTS) f.line("    vec3 relief_V_ts = u_trace_view;");
      // Fetches at level 0 (gradients 0), the footprint a plane's pixel at the trace's texel density (Tracer::set_footprint).
      f.line("    relief_trace_footprint_dx = u_trace_footprint.xy;");
      f.line("    relief_trace_footprint_dy = u_trace_footprint.zw;");
    }
    if (needs_ & kNeedNormal) f.line("    vec3 relief_N = vec3(0.0, 0.0, 1.0);");
    if (needs_ & kNeedTangent) f.line("    mat3 relief_TBN = mat3(1.0);");
    f.append(out(ShaderStage::Fragment).body);
    f.line("}");
    s.fragment = std::move(f.code);
  }

  // --- the include: relief_displace() for the host's fragment shader; no vertex shader ---

  void assemble_include(GeneratedShader& s) {
    Writer f;
    f.line("// Generated by Relief (target " + std::string(to_string(target_)) + ", displacement only). Do not edit: regenerate.");
    f.line("// Include it after your #version line (and, for GLSL ES, your precision statements): docs/EXPORT.md.");
    f.line("#define RELIEF_INCLUDE_MODE 1");
    f.line(dialect_.depth_convention());
    fragment_declarations(f, false, true, true);
    f.line("struct ReliefDisplacement {");
    f.line("    vec2 uv;       // the displaced uv, in the stage's uv (a texcoord node's tiling and offset applied)");
    f.line("    float depth;   // depth fraction of the hit: 0 the top surface, 1 the floor");
    f.line("    float offset;  // how far the hit lies behind the polygon along the view ray, in uv units");
    f.line("    float shadow;  // self-shadowing toward light_ts: 1 lit, 0 shadowed (1 when the stage's is off)");
    f.line("};");
    f.line("// uv: the mesh's uv; view_ts and light_ts: unit vectors toward the eye and the light in tangent space");
    f.line("// (x along +u, y along +v, z the normal); uv_dx, uv_dy: dFdx(uv) and dFdy(uv), taken in uniform control flow.");
    f.line("ReliefDisplacement relief_displace(vec2 uv, vec3 view_ts, vec3 light_ts, vec2 uv_dx, vec2 uv_dy) {");
    // The stage sees its uv through a texcoord node's tiling: its gradients scale with it.
    std::string scale = include_uv_scale();
    f.line("    relief_include_dx = uv_dx" + (scale.empty() ? "" : " * " + scale) + ";");
    f.line("    relief_include_dy = uv_dy" + (scale.empty() ? "" : " * " + scale) + ";");
    f.line("    vec2 relief_uv = uv;");
    if (needs_ & kNeedNormal) f.line("    vec3 relief_N = vec3(0.0, 0.0, 1.0);");
    if (needs_ & kNeedTangent) f.line("    mat3 relief_TBN = mat3(1.0);");
    f.line("    vec3 relief_V_ts = view_ts;");
    f.line("    vec3 relief_L_ts = light_ts;");
    f.append(out(ShaderStage::Fragment).body);
    f.line("}");
    s.fragment = std::move(f.code);
  }

  const Graph& g_;
  Target target_;
  const Dialect& dialect_;
  std::string file_;
  CodegenOptions opt_;
  Mode mode_;
  std::vector<int> order_;
  std::unordered_set<int> reachable_;
  unsigned needs_ = 0;
  bool writes_depth_ = false;
  int current_node_ = -1;
  StageOut out_[2];  // vertex, fragment
  std::vector<std::string> included_;
  std::vector<UniformInfo> uniforms_;
  std::vector<SamplerInfo> samplers_;
  std::vector<BakeInfo> bakes_;
  // Per node, the stage files it included: vertex displacement emits its height node's again.
  struct InstanceInclude {
    std::string rel;
    std::map<std::string, std::string> renames;
    std::vector<std::string> lines;
  };
  std::map<int, std::vector<InstanceInclude>> instance_includes_;
  DisplaceInfo displace_{-1, -1, -1, 0};
  std::map<std::pair<int, std::string>, std::optional<EmitContext::HeightSource>> height_sources_;
  std::optional<EmitContext::HeightSource> vertex_height_;  // the field a stage made callable in the vertex shader
  std::vector<std::string> vertex_samplers_;                // samplers the vertex shader reads
  Diagnostics diags_;
};

// --- NodeEmitter ---

std::string NodeEmitter::in(const std::string& port) {
  const PortDesc* p = type_.input(port);
  if (!p) {
    gen_.error(node_, port, "internal: emitter asked for unknown input (registry entry is wrong)");
    return "0.0";
  }
  const Graph& g = gen_.graph();
  if (const Link* l = g.link_into({node_.id, port})) {
    const Node* src = g.find(l->from.node);
    const NodeType* st = Registry::instance().find(src->type);
    const PortDesc* op = st->output(l->from.port);
    return convert_expr(output_name(src->id, *op), op->type, p->type);
  }
  if (!p->fallback.empty() && p->fallback[0] == '@') {
    for (const Builtin& b : builtins())
      if (p->fallback == b.name) {
        gen_.require(b.needs);
        return b.expr;
      }
    gen_.error(node_, port, "internal: unknown builtin " + p->fallback);
    return "0.0";
  }
  if (p->fallback.empty()) {
    gen_.error(node_, port, "input is not connected and has no default");
    return "0.0";
  }
  return p->fallback;
}

bool NodeEmitter::connected(const std::string& port) const {
  return gen_.graph().link_into({node_.id, port}) != nullptr;
}

std::string NodeEmitter::out(const std::string& port) {
  const PortDesc* p = type_.output(port);
  if (!p) {
    gen_.error(node_, port, "internal: emitter named an unknown output");
    return "relief_invalid";
  }
  return output_name(node_.id, *p);
}

bool NodeEmitter::used(const std::string& port) const {
  for (const Link& l : gen_.graph().links)
    if (l.from.node == node_.id && l.from.port == port && gen_.reachable(l.to.node)) return true;
  return false;
}

std::string NodeEmitter::param(const std::string& name) {
  const ParamDesc* p = type_.param(name);
  if (!p) {
    gen_.error(node_, "", "internal: emitter asked for unknown parameter " + name);
    return "0.0";
  }
  const Value& v = value(name);
  if (p->uniform_for(v)) return gen_.uniform(node_, *p, v);
  return glsl_literal(v);
}

const Value& NodeEmitter::value(const std::string& name) const {
  static const Value kZero;
  const Value* v = gen_.graph().param(node_, name);
  return v ? *v : kZero;
}

std::string NodeEmitter::sampler(PortType type, const std::string& texture_param) {
  const ParamDesc* p = type_.param(texture_param);
  if (!p || p->kind != ParamKind::Texture) {
    gen_.error(node_, "", "internal: " + texture_param + " is not a texture parameter");
    return "t_invalid";
  }
  return gen_.sampler(node_, type, *p, value(texture_param));
}

EmitContext::BakeRef NodeEmitter::bake(const std::string& kind, const std::string& field_port, int slices, bool packable) {
  return gen_.bake(node_, kind, field_port, slices, packable);
}
const EmitContext::HeightSource* NodeEmitter::height_source(const std::string& field_port) {
  return gen_.height_source(node_, field_port, type_.title);
}
std::string NodeEmitter::displacement_depth(const std::string& field_port) { return gen_.displacement_depth(node_, field_port); }
std::optional<EmitContext::VertexUV> NodeEmitter::vertex_uv(const std::string& uv_port) { return gen_.vertex_uv(node_, uv_port); }
bool NodeEmitter::vertex_field(const std::string& field_port) { return gen_.vertex_field(node_, field_port); }
bool NodeEmitter::vertex_sampler(const std::string& port) {
  if (!connected(port)) return false;
  gen_.vertex_sampler(node_, in(port));
  return true;
}
bool NodeEmitter::dense_mesh(int resolution) { return gen_.dense_mesh(node_, resolution); }
void NodeEmitter::include_once(ShaderStage stage, const std::string& file) { gen_.include_once(stage, file, node_); }
bool NodeEmitter::file_mentions(const std::string& file, const std::string& name) { return gen_.file_mentions(file, name, node_); }
void NodeEmitter::include_instance(ShaderStage stage, const std::string& file, const std::map<std::string, std::string>& renames) {
  gen_.include_instance(stage, file, renames, node_);
}
void NodeEmitter::line(ShaderStage stage, const std::string& code) { gen_.body(stage, code); }
void NodeEmitter::line_from(ShaderStage stage, const std::string& code, const std::string& file, int file_line) {
  gen_.body(stage, code, file, file_line);
}
void NodeEmitter::global(ShaderStage stage, const std::string& code) { gen_.global(stage, code); }
void NodeEmitter::frag_output(const std::string& expr) { gen_.frag_output(expr); }
void NodeEmitter::frag_depth(const std::string& expr) { gen_.frag_depth(expr); }
void NodeEmitter::require(unsigned needs) { gen_.require(needs); }

}  // namespace

CodegenResult generate(const Graph& g, Target target, const std::string& file, const CodegenOptions& options) {
  if (options.include_node >= 0 && options.trace_node < 0) {
    // The include leaves the depth write and the silhouette clip to the host: it returns the offset and the uv.
    Graph copy = g;
    if (Node* n = copy.find(options.include_node))
      if (const NodeType* t = Registry::instance().find(n->type))
        for (const auto& p : t->params)
          if (p.name == "depth_offset" || p.name == "silhouette_clip") n->params[p.name] = Value::b(false);
    return Generator(copy, target, file, options).run();
  }
  return Generator(g, target, file, options).run();
}

}  // namespace relief
