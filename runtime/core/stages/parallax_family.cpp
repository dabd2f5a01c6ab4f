// The parallax family: what every parallax stage file gets around its own declaration (the frame's ports and
// parameters, the trace setup and its options), the emitter that instantiates a stage file per node, and the
// per-pixel dispatch that runs several of them by view angle. The stage files themselves are read by stage_decl.cpp.
#include "core/stages/parallax_family.hpp"

#include <cmath>
#include <set>

#include "core/model/bake_kind.hpp"
#include "core/stages/stage_decl.hpp"
#include "core/stages/stage_text.hpp"
#include "core/util/paths.hpp"

namespace relief {

namespace fs = std::filesystem;
using namespace stage_text;

// Placeholders a parallax stage's @call and @define may use besides its parameters.
const std::set<std::string>& parallax_placeholders() {
  static const std::set<std::string> k = {"uv", "view", "start", "delta", "dx", "dy", "hit_d"};
  return k;
}

namespace {

// The files around every parallax stage's trace (shaders/stages/), and what they define.
const char* const kFrameFiles[] = {"stages/trace.glsl", "stages/trace_lod_fade.glsl", "stages/trace_shadow.glsl",
                                   "stages/trace_depth_offset.glsl"};

// The parameters every parallax stage has: the frame (depth, reference plane) before the stage's own, the
// options around the trace after them.
std::vector<ParamDesc> frame_params_before() {
  std::vector<ParamDesc> v(2);
  v[0] = depth_param(0.05, "depth of the deepest point (h = 0) below the top, in uv units");
  v[1].name = "reference_plane";
  v[1].def = Value::f(1.0);
  v[1].doc = "height of the polygon: 1 = top surface (all relief below), 0.5 = mid; HEIGHT_BIAS = -reference * depth";
  return v;
}

std::vector<ParamDesc> frame_params_after() {
  auto f = [](const char* name, double def, double lo, double hi, const char* doc) {
    ParamDesc p;
    p.name = name;
    p.def = Value::f(def);
    p.min = lo;
    p.max = hi;
    p.doc = doc;
    return p;
  };
  auto b = [](const char* name, const char* doc) {
    ParamDesc p;
    p.name = name;
    p.kind = ParamKind::Bool;
    p.def = Value::b(false);
    p.live = false;
    p.doc = doc;
    return p;
  };
  std::vector<ParamDesc> v;
  ParamDesc shadow;
  shadow.name = "self_shadow";
  shadow.kind = ParamKind::Enum;
  shadow.choices = {"off", "hard", "soft"};
  shadow.def = Value::e("off");
  shadow.live = false;
  shadow.doc = "self-shadowing toward the light: off, hard, soft (Tatarchuk)";
  v.push_back(shadow);
  ParamDesc steps = f("shadow_steps", 16, 1, 256, "samples along the light ray");
  steps.kind = ParamKind::Int;
  steps.def = Value::i(16);
  v.push_back(steps);
  v.push_back(f("shadow_softness", 8.0, 0.0, 64.0, "soft shadows: penumbra sharpness"));
  v.push_back(b("depth_offset", "write gl_FragDepth from the hit (pixel depth offset)"));
  v.push_back(b("silhouette_clip", "discard pixels whose hit leaves [0,1]^2 (non-tiling meshes)"));
  v.push_back(b("lod_fade", "fade the displacement out beyond a mip level"));
  v.push_back(f("fade_start", 5.0, 0.0, 16.0, "mip level where the fade starts (HDRP: 5)"));
  v.push_back(f("fade_range", 1.0, 0.01, 8.0, "mip levels over which it fades out"));
  return v;
}

struct ParamTable {
  std::vector<ParamDesc> params;
  const ParamDesc* param(const std::string& name) const {
    for (const auto& p : params)
      if (p.name == name) return &p;
    return nullptr;
  }
};

// One stage traced by a parallax node: a plain stage node (branch null: its own parameters, live ones as
// uniforms) or one branch of a dispatch node (its parameters as literals).
struct TraceBranch {
  const StageDecl* decl = nullptr;
  const ParamTable* table = nullptr;  // the stage's parameters: common and its own
  const Branch* branch = nullptr;
  std::string suffix;                 // appended to the per-node function names ("" or "_b1")
};

// The stage's call, or a dispatch's branches: the first whose footprint (min_texels) and view angle (max_angle)
// conditions hold runs. p: the node's prefix; its setup declared p + "dx" and p + "dy".
void emit_branch_calls(EmitContext& e, const std::vector<TraceBranch>& branches, const std::vector<std::string>& calls,
                       const std::vector<std::pair<std::string, int>>& call_origins, const std::string& p, const std::string& field,
                       const std::string& view) {
  if (calls.size() == 1) {
    e.line_from(ShaderStage::Fragment, "vec2 " + e.out("uv") + " = " + calls[0] + ";", call_origins[0].first, call_origins[0].second);
  } else {
    e.line(ShaderStage::Fragment, "vec2 " + e.out("uv") + ";");
    // A footprint condition (a branch's min_texels) reads the pixel's texels of the height map: sqrt |det J| of the
    // texel coordinates' screen Jacobian J = [dx dy] / texel, from the gradients the setup took. Only when a branch asks.
    bool footprint = false;
    for (const auto& b : branches) footprint |= !std::isnan(b.branch->min_texels);
    if (footprint) {
      e.line(ShaderStage::Fragment, "vec2 " + p + "texel = " + field + "_texel();");
      e.line(ShaderStage::Fragment, "vec2 " + p + "fdx = RELIEF_FOOTPRINT_DX(" + p + "dx), " + p + "fdy = RELIEF_FOOTPRINT_DY(" + p + "dy);");
      e.line(ShaderStage::Fragment, "float " + p + "texels = sqrt(abs(" + p + "fdx.x * " + p + "fdy.y - " + p + "fdx.y * " + p + "fdy.x) / (" + p +
             "texel.x * " + p + "texel.y));  // height-map texels per pixel");
    }
    for (size_t i = 0; i < calls.size(); ++i) {
      const Branch& br = *branches[i].branch;
      std::string head = i == 0 ? "if" : "else if";
      bool by_angle = std::isfinite(br.max_angle), by_texels = !std::isnan(br.min_texels);
      std::string what = "// " + br.method;
      if (by_texels) what += ", pixels of " + glsl_float(br.min_texels) + " texels or more";
      if (by_angle) what += std::string(by_texels ? " and" : ",") + " views within " + glsl_float(br.max_angle) + " deg of the normal";
      if (!by_angle && !by_texels) what += ", the remaining views";
      std::vector<std::string> conds;
      if (by_texels) conds.push_back(p + "texels >= " + glsl_float(br.min_texels));
      if (by_angle) conds.push_back(view + ".z >= " + glsl_float(std::cos(br.max_angle * M_PI / 180.0)));
      if (i + 1 < calls.size() && !conds.empty())
        e.line(ShaderStage::Fragment, head + " (" + (conds.size() == 2 ? conds[0] + " && " + conds[1] : conds[0]) + ") {  " + what);
      else
        e.line(ShaderStage::Fragment, "else {  " + what);
      e.line_from(ShaderStage::Fragment, "    " + e.out("uv") + " = " + calls[i] + ";", call_origins[i].first, call_origins[i].second);
      e.line(ShaderStage::Fragment, "}");
    }
  }
}

// The trace of a parallax node: the frame (setup, options) once, then each branch's stage, chosen per pixel by
// V.z when there are several. Only the branches listed generate code; only their bakes are asked for.
void emit_trace(EmitContext& e, const std::vector<TraceBranch>& branches, const std::vector<std::string>& frame_functions,
                const ParamTable& common) {
  e.include_once(ShaderStage::Fragment, "common/math.glsl");
  std::string field = e.in("field");
  const ParamDesc* shadow_p = common.param("self_shadow");
  int shadow = choice_index(*shadow_p, e.value("self_shadow"));
  bool lod_fade = e.value("lod_fade").num[0] != 0, depth_offset = e.value("depth_offset").num[0] != 0;
  std::map<std::string, std::string> base = {{"RELIEF_HEIGHT", field},
                                             {"RELIEF_HEIGHT_TEXEL", field + "_texel"},
                                             {"RELIEF_SELF_SHADOW", std::to_string(shadow)}};
  std::string p = "n" + std::to_string(e.node_id()) + "_";
  std::map<std::string, std::string> frame = {{"start", p + "start"}, {"delta", p + "delta"}, {"dx", p + "dx"},
                                              {"dy", p + "dy"}, {"hit_d", e.out("depth")}};
  for (const auto& f : frame_functions) base[f] = e.local(f);
  std::vector<std::string> stage_files;  // every branch's files: the texel helpers are included once per node
  for (const TraceBranch& b : branches) stage_files.insert(stage_files.end(), b.decl->files.begin(), b.decl->files.end());
  if (!add_height_texels(e, "field", stage_files, &base)) return;
  // Options are separate files, included only when on (include_instance defines only the names a file uses).
  e.include_instance(ShaderStage::Fragment, "stages/trace.glsl", base);
  if (lod_fade) e.include_instance(ShaderStage::Fragment, "stages/trace_lod_fade.glsl", base);
  if (shadow) e.include_instance(ShaderStage::Fragment, "stages/trace_shadow.glsl", base);
  if (depth_offset) e.include_instance(ShaderStage::Fragment, "stages/trace_depth_offset.glsl", base);

  // A branch's value of a parameter: its own setting (or the stage's default) for the stage's parameters, the
  // node's for the common ones.
  auto own = [](const TraceBranch& b, const std::string& name) -> const ParamDesc* {
    return b.branch ? b.decl->param(name) : nullptr;
  };
  auto value_of = [&](const TraceBranch& b, const std::string& name) -> Value {
    if (const ParamDesc* sp = own(b, name)) {
      auto it = b.branch->params.find(name);
      return it != b.branch->params.end() ? it->second : sp->def;
    }
    return e.value(name);
  };
  std::vector<std::string> calls;
  std::vector<std::pair<std::string, int>> call_origins;  // each call's @call line: glslang's errors there name it
  bool tiling_declared = false;
  for (const TraceBranch& b : branches) {
    const StageDecl& d = *b.decl;
    std::map<std::string, std::string> renames = base, local_frame = frame;
    auto plain = [&](const std::string& name, std::string* v) {
      if (auto it = local_frame.find(name); it != local_frame.end()) {
        *v = it->second;
        return true;
      }
      if (name == "uv" || name == "view") {
        *v = e.in(name);
        return true;
      }
      // A dispatch node has none of a stage's extra inputs: its branches take the unconnected path.
      if (name.rfind("connected.", 0) == 0) {
        *v = !b.branch && e.connected(name.substr(10)) ? "1" : "0";
        return true;
      }
      if (name.rfind("in.", 0) == 0) {
        *v = !b.branch && e.connected(name.substr(3)) ? e.in(name.substr(3)) : "";
        return true;
      }
      const ParamDesc* pd = b.table->param(name);
      if (!pd) return false;
      Value val = value_of(b, name);
      *v = param_placeholder(*pd, val, [&] { return own(b, name) ? glsl_literal(val) : e.param(name); });
      return true;
    };
    auto param = [&](const std::string& n) { return b.table->param(n); };
    auto value = [&](const std::string& n) { return value_of(b, n); };
    auto lookup = [&](const std::string& name, std::string* v) { return expand_compared(name, v, param, value, plain); };
    if (!d.bake.kind.empty()) {
      int slices = find_bake_kind(d.bake.kind)->volume ? int(value_of(b, "slices").num[0]) : 0;
      EmitContext::BakeRef ref = e.bake(d.bake.kind, "field", slices, d.bake.reads_packed);
      e.include_once(ShaderStage::Fragment, "common/patch.glsl");
      renames[d.bake.sampler_macro] = ref.sampler;
      renames[d.bake.wrap_macro] = ref.wrap == "clamp" ? "1" : ref.wrap == "mirror" ? "2" : "0";
      renames[d.bake.sampler_macro + "_PACKED"] = ref.packed ? "1" : "0";  // the distance volume's 8-bit form
      if (!tiling_declared) e.line(ShaderStage::Fragment, "vec2 " + p + "tiling = " + ref.tiling + ", " + p + "offset = " + ref.offset + ";");
      tiling_declared = true;
      local_frame["tiling"] = p + "tiling";
      local_frame["offset"] = p + "offset";
    }
    expand_defines(d.defines, param, value, lookup, &renames);
    clamp_loop_bounds(d.loop_bounds, &renames);
    auto rename = [&](const std::string& f) { return e.local(f) + b.suffix; };
    for (const auto& f : d.functions) renames[f] = rename(f);
    for (const auto& f : d.files) e.include_instance(ShaderStage::Fragment, f, renames);
    std::string call;
    expand(rename_idents(d.call, d.functions, rename), lookup, &call, nullptr);
    calls.push_back(call);
    call_origins.push_back({d.files.back(), d.call_line});
  }

  std::string uv = e.in("uv"), view = e.in("view"), depth = e.param("depth"), ref = e.param("reference_plane");
  e.line(ShaderStage::Fragment, "vec2 " + p + "start, " + p + "delta, " + p + "dx, " + p + "dy;");
  std::string depth_expr = depth;
  if (lod_fade) {
    // The fade needs the gradients the setup takes; take them here too (uniform control flow).
    depth_expr = p + "faded_depth";
    e.line(ShaderStage::Fragment, "float " + depth_expr + " = " + depth + " * " + e.local("relief_lod_fade") + "(relief_uv_dx(" + uv +
           "), relief_uv_dy(" + uv + "), " + e.param("fade_start") + ", " + e.param("fade_range") + ");");
  }
  // The setup takes the uv gradients, so it runs before any branch (derivatives need uniform control flow).
  e.line(ShaderStage::Fragment, e.local("relief_trace_setup") + "(" + uv + ", " + view + ", " + depth_expr + ", " + ref + ", " + p + "start, " +
         p + "delta, " + p + "dx, " + p + "dy);");
  e.line(ShaderStage::Fragment, "float " + e.out("depth") + ";");
  emit_branch_calls(e, branches, calls, call_origins, p, field, view);
  if (depth_offset) {
    e.require(kNeedPosition | kNeedViewWS);
    // Taken before any discard: derivatives after a discard are undefined.
    e.line(ShaderStage::Fragment, "float " + p + "world_per_uv = length(dFdx(v_pos_ws)) / max(length(" + p + "dx), 1e-20);");
  }
  if (e.value("silhouette_clip").num[0] != 0)
    e.line(ShaderStage::Fragment, "if (any(lessThan(" + e.out("uv") + ", vec2(0.0))) || any(greaterThan(" + e.out("uv") + ", vec2(1.0)))) discard;");
  if (depth_offset)
    e.frag_depth(e.local("relief_hit_depth") + "(v_pos_ws, relief_V_ws, " + view + ".z, " + e.out("depth") + ", " + depth +
                 ", " + ref + ", " + p + "world_per_uv, u_view_proj)");
  if (shadow) {
    e.require(kNeedLightTS);
    e.line(ShaderStage::Fragment, "float " + e.out("shadow") + " = " + e.local("relief_self_shadow") + "(" + e.out("uv") + ", " + e.out("depth") +
           ", relief_L_ts, " + depth + ", " + e.param("shadow_steps") + ", " + e.param("shadow_softness") + ", " + p +
           "dx, " + p + "dy);");
  } else if (e.used("shadow")) {
    e.line(ShaderStage::Fragment, "float " + e.out("shadow") + " = 1.0;");
  }
}

// The functions of the files around the trace, from their own headers.
std::vector<std::string> frame_function_names() {
  std::vector<std::string> names;
  for (const char* f : kFrameFiles) {
    std::string text;
    if (read_text(resource_dirs().shaders / f, &text))
      for (const auto& fn : read_header(text).functions) names.push_back(fn);
  }
  return names;
}

// What every parallax node type has, a stage's or the dispatch's: the height field, uv and view in (and the stage's
// own extra inputs), the hit's uv, depth and shadow out, the frame's parameters around the stage's own.
void parallax_frame(NodeType& t, const std::vector<PortDesc>& extra_inputs, const std::vector<ParamDesc>& own) {
  auto port = [](const char* name, PortType type, bool required, const char* fallback, const char* doc) {
    return PortDesc{name, type, required, fallback, doc};
  };
  t.inputs = {port("field", PortType::HeightField, true, "", "height field"),
              port("uv", PortType::Vec2, false, "@uv", "entry uv"),
              port("view", PortType::Vec3, false, "@view_ts", "tangent-space view vector (toward the eye)")};
  for (const auto& in : extra_inputs) t.inputs.push_back(in);
  t.outputs = {port("uv", PortType::Vec2, false, "", "displaced uv (the hit)"),
               port("depth", PortType::Float, false, "", "hit depth fraction d in [0,1] (0 = top surface)"),
               port("shadow", PortType::Float, false, "", "1 lit, 0 in shadow (self_shadow on; else 1)")};
  t.params = frame_params_before();
  for (const auto& p : own) t.params.push_back(p);
  for (const auto& p : frame_params_after()) t.params.push_back(p);
  t.needs = kNeedViewTS;
}

}  // namespace

NodeType parallax_node_type(const StageDecl& d, bool user) {
  NodeType t = declared_node_type(d, user);
  t.bake = d.bake.kind;
  t.bench = d.bench;
  t.fit = d.fit;
  parallax_frame(t, d.inputs, d.params);
  t.cost = d.cost + "; + shadow_steps with self_shadow";
  auto decl = t.decl;
  std::vector<std::string> frame_functions = frame_function_names();
  auto table = std::make_shared<const ParamTable>(ParamTable{t.params});
  t.emit = [decl, frame_functions, table](EmitContext& e) {
    emit_trace(e, {TraceBranch{decl.get(), table.get(), nullptr, ""}}, frame_functions, *table);
  };
  return t;
}

NodeType dispatch_node_type() {
  NodeType t;
  t.id = "dispatch";
  t.family = Family::Parallax;
  t.has_branches = true;
  t.title = "Per-pixel dispatch by view angle and footprint";
  t.doc = "Runs a cheap stage where the view is steep and a more accurate one where it grazes: its branches (written by "
          "relief fit, or by hand) each name a parallax stage, its settings and the largest view angle it serves; a branch "
          "may instead (or also) serve the pixels that see at least min_texels texels of the height map (minified "
          "pixels, where an error of a texel is a fraction of a pixel). A pixel takes the first branch whose conditions "
          "hold. Only the branches listed generate code, and only their bakes run.";
  t.cost = "the cost of the branch the pixel's view angle selects (one branch per pixel), plus one compare per branch";
  t.failure_mode = "each branch's own; a threshold set where the cheaper branch is already off shows as a seam";
  parallax_frame(t, {}, {});
  auto common = std::make_shared<const ParamTable>(ParamTable{t.params});
  std::vector<std::string> frame_functions = frame_function_names();
  t.emit = [common, frame_functions](EmitContext& e) {
    const Registry& reg = Registry::instance();
    std::vector<ParamTable> tables;
    tables.reserve(e.branches().size());
    std::vector<TraceBranch> branches;
    for (size_t i = 0; i < e.branches().size(); ++i) {
      const Branch& b = e.branches()[i];
      const NodeType* bt = reg.find(b.method);
      if (!bt || !bt->decl) continue;  // validation reported it
      tables.push_back(ParamTable{bt->params});
      branches.push_back({bt->decl.get(), &tables.back(), &b, "_b" + std::to_string(i)});
    }
    if (!branches.empty()) emit_trace(e, branches, frame_functions, *common);
  };
  return t;
}

}  // namespace relief
