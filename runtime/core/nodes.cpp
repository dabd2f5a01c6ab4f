// Every built-in node type, in one place: ports, parameters (type, default, range, live or structural),
// requirements, cost model, failure mode and the GLSL each emits (most of it in shaders/stages/).
#include <functional>
#include <map>
#include <string>

#include "core/registry.hpp"

namespace relief {

namespace {

PortDesc port(std::string name, PortType type, bool required, std::string fallback, std::string doc) {
  return {std::move(name), type, required, std::move(fallback), std::move(doc)};
}

ParamDesc fparam(std::string name, double def, double lo, double hi, std::string doc, bool live = true) {
  ParamDesc p;
  p.name = std::move(name);
  p.kind = ParamKind::Float;
  p.def = Value::f(def);
  p.min = lo;
  p.max = hi;
  p.live = live;
  p.doc = std::move(doc);
  return p;
}

ParamDesc iparam(std::string name, int def, int lo, int hi, std::string doc, bool live = true) {
  ParamDesc p = fparam(std::move(name), def, lo, hi, std::move(doc), live);
  p.kind = ParamKind::Int;
  p.def = Value::i(def);
  return p;
}

ParamDesc vparam(std::string name, Value def, double lo, double hi, std::string doc) {
  ParamDesc p;
  p.name = std::move(name);
  p.kind = def.kind;
  p.def = std::move(def);
  p.min = lo;
  p.max = hi;
  p.doc = std::move(doc);
  return p;
}

ParamDesc bparam(std::string name, bool def, std::string doc) {
  ParamDesc p;
  p.name = std::move(name);
  p.kind = ParamKind::Bool;
  p.def = Value::b(def);
  p.live = false;
  p.doc = std::move(doc);
  return p;
}

ParamDesc eparam(std::string name, std::vector<std::string> choices, std::string doc) {
  ParamDesc p;
  p.name = std::move(name);
  p.kind = ParamKind::Enum;
  p.def = Value::e(choices.front());
  p.choices = std::move(choices);
  p.live = false;
  p.doc = std::move(doc);
  return p;
}

ParamDesc tparam(std::string name, std::string doc) {
  ParamDesc p;
  p.name = std::move(name);
  p.kind = ParamKind::Texture;
  p.def = Value::tex("");
  p.live = false;
  p.doc = std::move(doc);
  return p;
}

int choice_index(const EmitContext& e, const std::string& param, const std::vector<std::string>& choices) {
  const Value& v = e.value(param);
  for (size_t i = 0; i < choices.size(); ++i)
    if (choices[i] == v.str) return static_cast<int>(i);
  return 0;
}

void add_sources(Registry& r) {
  NodeType t;
  t.id = "texture";
  t.category = "source";
  t.title = "Texture";
  t.doc = "A 2D image file, loaded as a float texture with mipmaps; the path is relative to the material file.";
  t.outputs = {port("tex", PortType::Sampler2D, false, "", "the texture")};
  t.params = {tparam("file", "image file (PNG, TIFF, EXR), relative to the material"),
              eparam("wrap", {"repeat", "clamp", "mirror"}, "wrap mode")};
  t.cost = "0 (the fetch is counted by the stage that samples it)";
  t.failure_mode = "a missing or unreadable file is a validation error naming the node";
  t.emit = [](EmitContext& e) { e.sampler(PortType::Sampler2D, "file"); };
  r.add(std::move(t));

  t = {};
  t.id = "texcoord";
  t.category = "source";
  t.title = "Texture coordinates";
  t.doc = "The mesh's UV, tiled and offset: uv * tiling + offset.";
  t.outputs = {port("uv", PortType::Vec2, false, "", "transformed uv")};
  t.params = {vparam("tiling", Value::v2(1, 1), -1000, 1000, "repetitions per mesh UV unit"),
              vparam("offset", Value::v2(0, 0), -1000, 1000, "uv offset")};
  t.needs = kNeedUV;
  t.cost = "0 fetches";
  t.failure_mode = "none";
  t.emit = [](EmitContext& e) {
    e.line("vec2 " + e.out("uv") + " = relief_uv * " + e.param("tiling") + " + " + e.param("offset") + ";");
  };
  r.add(std::move(t));

  t = {};
  t.id = "sample";
  t.category = "source";
  t.title = "Sample texture";
  t.doc = "Samples a texture at a uv (for colour maps at the displaced uv).";
  t.inputs = {port("map", PortType::Sampler2D, true, "", "texture"),
              port("uv", PortType::Vec2, false, "@uv", "where to sample")};
  t.outputs = {port("rgba", PortType::Vec4, false, "", "the texel"), port("rgb", PortType::Vec3, false, "", "colour"),
               port("r", PortType::Float, false, "", "first channel")};
  t.cost = "1 fetch";
  t.failure_mode = "implicit derivatives at a displaced uv blur at depth discontinuities";
  t.emit = [](EmitContext& e) {
    std::string v = e.local("texel");
    e.line("vec4 " + v + " = texture(" + e.in("map") + ", " + e.in("uv") + ");");
    if (e.used("rgba")) e.line("vec4 " + e.out("rgba") + " = " + v + ";");
    if (e.used("rgb")) e.line("vec3 " + e.out("rgb") + " = " + v + ".rgb;");
    if (e.used("r")) e.line("float " + e.out("r") + " = " + v + ".r;");
  };
  r.add(std::move(t));
}

void add_height(Registry& r) {
  static const std::vector<std::string> kChannels = {"r", "g", "b", "a"};
  NodeType t;
  t.id = "height";
  t.category = "height";
  t.title = "Height fetch";
  t.doc = "Turns a texture channel into a height field h(uv) in [0,1] (1 = top): h * scale + bias, optionally "
          "inverted, with its own tiling and offset. Stages that march through it fetch with textureGrad.";
  t.inputs = {port("map", PortType::Sampler2D, true, "", "height texture"),
              port("uv", PortType::Vec2, false, "@uv", "where the `height` output samples")};
  t.outputs = {port("field", PortType::HeightField, false, "", "the height field, for parallax and normal stages"),
               port("height", PortType::Float, false, "", "h at `uv`")};
  t.params = {eparam("channel", kChannels, "texture channel holding the height"),
              bparam("invert", false, "use 1 - h (for depth maps, where white is deep)"),
              fparam("scale", 1.0, -16.0, 16.0, "HEIGHT_SCALE: h * scale + bias"),
              fparam("bias", 0.0, -16.0, 16.0, "HEIGHT_BIAS: h * scale + bias"),
              vparam("tiling", Value::v2(1, 1), -1000, 1000, "extra tiling of the height texture"),
              vparam("offset", Value::v2(0, 0), -1000, 1000, "extra offset of the height texture")};
  t.cost = "1 fetch per evaluation (callers count their evaluations)";
  t.failure_mode = "NaN texels or values outside [0,1] after scale/bias: sanitized to [0,1], NaN -> 0";
  t.emit = [](EmitContext& e) {
    e.include_once("common/math.glsl");
    std::string fn = e.out("field");
    std::string tex = e.in("map");
    e.include_instance("stages/height.glsl",
                       {{"RELIEF_HEIGHT_FN", fn},
                        {"RELIEF_HEIGHT_TEXEL_FN", fn + "_texel"},
                        {"RELIEF_HEIGHT_TEX", tex},
                        {"RELIEF_HEIGHT_CHANNEL", std::to_string(choice_index(e, "channel", kChannels))},
                        {"RELIEF_HEIGHT_INVERT", e.value("invert").num[0] != 0 ? "1" : "0"},
                        {"RELIEF_HEIGHT_SCALE", e.param("scale")},
                        {"RELIEF_HEIGHT_BIAS", e.param("bias")},
                        {"RELIEF_HEIGHT_TILING", e.param("tiling")},
                        {"RELIEF_HEIGHT_OFFSET", e.param("offset")}});
    if (e.used("height")) {
      std::string uv = e.in("uv");
      e.line("float " + e.out("height") + " = " + fn + "(" + uv + ", dFdx(" + uv + "), dFdy(" + uv + "));");
    }
  };
  r.add(std::move(t));
}

// Functions the parallax stage files define; renamed per node so that several stages can coexist.
const char* const kTraceFunctions[] = {
    "relief_trace_setup", "relief_lod_fade", "relief_self_shadow", "relief_hit_depth", "relief_parallax",
    "relief_parallax_offset_limited", "relief_slope_normal", "relief_slope_step", "relief_parallax_slope",
    "relief_parallax_iterative", "relief_step_count", "relief_linear_search", "relief_linear", "relief_binary",
    "relief_bisect", "relief_secant_refine", "relief_secant", "relief_relief", "relief_pom",
    "relief_pyr_texel", "relief_pyramidal", "relief_sph_texel", "relief_sphere", "relief_cone_texel", "relief_cone",
    "relief_cone_move", "relief_cone_cell_exit", "relief_cone_walk", "relief_cone_height", "relief_relaxed_cone",
    "relief_cone_corners", "relief_cone_next_cell", "relief_cone_advance", "relief_cone_start"};

// One parallax stage: what differs between them. Everything else (ports, the trace frame, the options
// around the trace, guards) is shared by add_parallax_stage.
struct ParallaxSpec {
  std::string id, title, doc, cost, failure;
  std::vector<std::string> files;          // shaders/stages/..., in include order
  std::vector<ParamDesc> params;           // stage-specific parameters
  bool slope_normal = false;               // takes an optional normal map (slope-based stages)
  // The call, given the per-node function name and the setup variables' prefix.
  std::function<std::string(EmitContext&, const std::string& fn, const std::string& p)> call;
  // Stages that trace a baked structure declare it here and add its macros to the renames.
  std::function<void(EmitContext&, std::map<std::string, std::string>& renames)> prepare = {};
};

ParamDesc steps_param(const char* name, int def, const char* doc) { return iparam(name, def, 1, 256, doc); }

void add_parallax_stage(Registry& r, ParallaxSpec spec) {
  static const std::vector<std::string> kShadow = {"off", "hard", "soft"};
  NodeType t;
  t.id = spec.id;
  t.category = "parallax";
  t.title = spec.title;
  t.doc = spec.doc;
  t.inputs = {port("field", PortType::HeightField, true, "", "height field"),
              port("uv", PortType::Vec2, false, "@uv", "entry uv"),
              port("view", PortType::Vec3, false, "@view_ts", "tangent-space view vector (toward the eye)")};
  if (spec.slope_normal)
    t.inputs.push_back(port("normal_map", PortType::Sampler2D, false, "",
                            "tangent-space normal map (OpenGL green); unconnected: normals from the height field"));
  t.outputs = {port("uv", PortType::Vec2, false, "", "displaced uv (the hit)"),
               port("depth", PortType::Float, false, "", "hit depth fraction d in [0,1] (0 = top surface)"),
               port("shadow", PortType::Float, false, "", "1 lit, 0 in shadow (self_shadow on; else 1)")};
  t.params = {fparam("depth", 0.05, 0.0, 10.0, "depth of the deepest point (h = 0) below the top, in uv units"),
              fparam("reference_plane", 1.0, 0.0, 1.0,
                     "height of the polygon: 1 = top surface (all relief below), 0.5 = mid; HEIGHT_BIAS = -reference * depth")};
  for (auto& p : spec.params) t.params.push_back(p);
  t.params.push_back(eparam("self_shadow", kShadow, "self-shadowing toward the light: off, hard, soft (Tatarchuk)"));
  t.params.push_back(steps_param("shadow_steps", 16, "samples along the light ray"));
  t.params.push_back(fparam("shadow_softness", 8.0, 0.0, 64.0, "soft shadows: penumbra sharpness"));
  t.params.push_back(bparam("depth_offset", false, "write gl_FragDepth from the hit (pixel depth offset)"));
  t.params.push_back(bparam("silhouette_clip", false, "discard pixels whose hit leaves [0,1]^2 (non-tiling meshes)"));
  t.params.push_back(bparam("lod_fade", false, "fade the displacement out beyond a mip level"));
  t.params.push_back(fparam("fade_start", 5.0, 0.0, 16.0, "mip level where the fade starts (HDRP: 5)"));
  t.params.push_back(fparam("fade_range", 1.0, 0.01, 8.0, "mip levels over which it fades out"));
  t.needs = kNeedViewTS;
  t.cost = spec.cost + "; + shadow_steps with self_shadow";
  t.failure_mode = spec.failure;
  t.emit = [spec](EmitContext& e) {
    e.include_once("common/math.glsl");
    std::string field = e.in("field");
    int shadow = choice_index(e, "self_shadow", {"off", "hard", "soft"});
    bool lod_fade = e.value("lod_fade").num[0] != 0, depth_offset = e.value("depth_offset").num[0] != 0;
    std::map<std::string, std::string> renames = {{"RELIEF_HEIGHT", field},
                                                  {"RELIEF_HEIGHT_TEXEL", field + "_texel"},
                                                  {"RELIEF_SELF_SHADOW", std::to_string(shadow)}};
    if (spec.slope_normal) {
      bool from_map = e.connected("normal_map");
      renames["RELIEF_SLOPE_FROM_MAP"] = from_map ? "1" : "0";
      if (from_map) renames["RELIEF_SLOPE_MAP"] = e.in("normal_map");
      renames["RELIEF_SLOPE_DEPTH"] = e.param("depth");
    }
    for (const char* f : kTraceFunctions) renames[f] = e.local(f);
    if (spec.prepare) spec.prepare(e, renames);
    // Options are separate files, included only when on (include_instance defines only the names a file uses).
    e.include_instance("stages/trace.glsl", renames);
    if (lod_fade) e.include_instance("stages/trace_lod_fade.glsl", renames);
    if (shadow) e.include_instance("stages/trace_shadow.glsl", renames);
    if (depth_offset) e.include_instance("stages/trace_depth_offset.glsl", renames);
    for (const auto& f : spec.files) e.include_instance(f, renames);

    std::string p = "n" + std::to_string(e.node_id()) + "_";
    std::string uv = e.in("uv"), view = e.in("view"), depth = e.param("depth"), ref = e.param("reference_plane");
    e.line("vec2 " + p + "start, " + p + "delta, " + p + "dx, " + p + "dy;");
    std::string depth_expr = depth;
    if (lod_fade) {
      // The fade needs the gradients the setup takes; take them here too (uniform control flow).
      depth_expr = p + "faded_depth";
      e.line("float " + depth_expr + " = " + depth + " * " + e.local("relief_lod_fade") + "(relief_uv_dx(" + uv +
             "), relief_uv_dy(" + uv + "), " + e.param("fade_start") + ", " + e.param("fade_range") + ");");
    }
    e.line(e.local("relief_trace_setup") + "(" + uv + ", " + view + ", " + depth_expr + ", " + ref + ", " + p + "start, " +
           p + "delta, " + p + "dx, " + p + "dy);");
    e.line("float " + e.out("depth") + ";");
    e.line("vec2 " + e.out("uv") + " = " + spec.call(e, e.local("relief_" + spec.id), p) + ";");
    if (depth_offset) {
      e.require(kNeedPosition | kNeedViewWS);
      // Taken before any discard: derivatives after a discard are undefined.
      e.line("float " + p + "world_per_uv = length(dFdx(v_pos_ws)) / max(length(" + p + "dx), 1e-20);");
    }
    if (e.value("silhouette_clip").num[0] != 0)
      e.line("if (any(lessThan(" + e.out("uv") + ", vec2(0.0))) || any(greaterThan(" + e.out("uv") + ", vec2(1.0)))) discard;");
    if (depth_offset)
      e.frag_depth(e.local("relief_hit_depth") + "(v_pos_ws, relief_V_ws, " + view + ".z, " + e.out("depth") + ", " + depth +
                   ", " + ref + ", " + p + "world_per_uv, u_view_proj)");
    if (shadow) {
      e.require(kNeedLightTS);
      e.line("float " + e.out("shadow") + " = " + e.local("relief_self_shadow") + "(" + e.out("uv") + ", " + e.out("depth") +
             ", relief_L_ts, " + depth + ", " + e.param("shadow_steps") + ", " + e.param("shadow_softness") + ", " + p +
             "dx, " + p + "dy);");
    } else if (e.used("shadow")) {
      e.line("float " + e.out("shadow") + " = 1.0;");
    }
  };
  r.add(std::move(t));
}

// Declares the baked structure a precomputed-information stage traces (and its macros), and the height
// node's tiling and offset, which the trace needs to follow the height field's uv mapping.
std::function<void(EmitContext&, std::map<std::string, std::string>&)> baked(std::string kind, std::string sampler_macro,
                                                                                std::string wrap_macro) {
  return [=](EmitContext& e, std::map<std::string, std::string>& renames) {
    int slices = e.value("slices").kind == ParamKind::Int ? int(e.value("slices").num[0]) : 0;
    EmitContext::BakeRef b = e.bake(kind, "field", slices);
    e.include_once("common/patch.glsl");
    renames[sampler_macro] = b.sampler;
    renames[wrap_macro] = b.wrap == "clamp" ? "1" : b.wrap == "mirror" ? "2" : "0";
    std::string p = "n" + std::to_string(e.node_id()) + "_";
    e.line("vec2 " + p + "tiling = " + b.tiling + ", " + p + "offset = " + b.offset + ";");
  };
}

void add_parallax(Registry& r) {
  auto setup_args = [](const std::string& p) { return p + "start, " + p + "delta"; };
  auto grads = [](const std::string& p) { return p + "dx, " + p + "dy"; };
  auto search_steps = [] {
    return std::vector<ParamDesc>{steps_param("min_steps", 8, "linear steps looking straight at the surface"),
                                  steps_param("max_steps", 32, "linear steps at grazing angles")};
  };
  add_parallax_stage(r, {"parallax", "Parallax mapping (Kaneko)",
                         "Kaneko 2001: one height sample, uv' = uv + (h - reference) * depth * V.xy / V.z.", "1 fetch",
                         "1/V.z blows up at grazing angles (texture swims); no occlusion. Guard: V.z clamped to 1e-4",
                         {"stages/parallax.glsl"}, {}, false,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + e.in("uv") + ", " + setup_args(p) + ", " + grads(p) + ", " + e.out("depth") + ")";
                         }});
  add_parallax_stage(r, {"parallax_offset_limited", "Parallax mapping with offset limiting (Welsh)",
                         "Welsh 2004: uv' = uv + (h - reference) * depth * V.xy, the shift bounded by depth.", "1 fetch",
                         "less apparent depth at steep views; no occlusion", {"stages/parallax_offset_limited.glsl"}, {}, false,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + e.in("uv") + ", " + e.in("view") + ", " + e.param("depth") + ", " +
                                  e.param("reference_plane") + ", " + grads(p) + ", " + e.out("depth") + ")";
                         }});
  add_parallax_stage(r, {"parallax_slope", "Parallax with slope (tangent plane)",
                         "Intersects the view ray with the tangent plane at the entry point: uv' = uv + z * N.z / dot(N, V) * V.xy.",
                         "2 fetches with a normal map, 5 without",
                         "dot(N, V) -> 0 at silhouettes of the relief (guard: clamped); one plane only",
                         {"stages/parallax_slope.glsl"}, {}, true,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + e.in("uv") + ", " + e.in("view") + ", " + e.param("depth") + ", " +
                                  e.param("reference_plane") + ", " + grads(p) + ", " + e.out("depth") + ")";
                         }});
  add_parallax_stage(r, {"parallax_iterative", "Iterative parallax (Premecz)",
                         "Repeats the slope step k times from the uv the last one reached.",
                         "2 * iterations fetches with a normal map, 5 * iterations without",
                         "can converge to a wrong layer on steep or thin features; bounded k",
                         {"stages/parallax_slope.glsl", "stages/parallax_iterative.glsl"},
                         {iparam("iterations", 4, 1, 32, "slope steps")}, true,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + e.in("uv") + ", " + e.in("view") + ", " + e.param("depth") + ", " +
                                  e.param("reference_plane") + ", " + e.param("iterations") + ", " + grads(p) + ", " +
                                  e.out("depth") + ")";
                         }});
  add_parallax_stage(r, {"linear", "Linear search (steep parallax)",
                         "McGuire & McGuire 2005: fixed steps in d until below the surface; the first sample below is the hit.",
                         "n + 1 fetches, n = round(mix(max_steps, min_steps, V.z))",
                         "stair-stepping; misses features thinner than a step", {"stages/linear.glsl"}, search_steps(), false,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + setup_args(p) + ", " + e.in("view") + ".z, " + e.param("min_steps") + ", " +
                                  e.param("max_steps") + ", " + grads(p) + ", " + e.out("depth") + ")";
                         }});
  add_parallax_stage(r, {"binary", "Binary search", "Bisects d in [0, 1] for refine_steps halvings, with no linear bracket.",
                         "refine_steps + 1 fetches",
                         "converges to a non-first (hidden) intersection where the ray crosses the surface several times",
                         {"stages/binary.glsl"}, {iparam("refine_steps", 8, 1, 32, "halvings")}, false,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + setup_args(p) + ", " + e.param("refine_steps") + ", " + grads(p) + ", " +
                                  e.out("depth") + ")";
                         }});
  add_parallax_stage(r, {"secant", "Secant search",
                         "Regula falsi on [0, 1]: the zero of the line through the bracket's ends, iterated until the step "
                         "is below tolerance.",
                         "refine_steps + 2 fetches at most",
                         "like binary search: a non-first intersection without a linear bracket",
                         {"stages/secant.glsl"},
                         {iparam("refine_steps", 5, 1, 32, "secant iterations"),
                          fparam("tolerance", 0.01, 0.0, 1.0, "stop when the step in d is below this (HDRP: 0.01)")},
                         false,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + setup_args(p) + ", " + e.param("refine_steps") + ", " + e.param("tolerance") +
                                  ", " + grads(p) + ", " + e.out("depth") + ")";
                         }});
  auto relief_params = search_steps();
  relief_params.push_back(iparam("refine_steps", 6, 0, 32, "binary halvings after the linear search"));
  add_parallax_stage(r, {"relief", "Relief mapping (linear + binary)",
                         "Policarpo, Oliveira & Comba 2005: a linear search brackets the first crossing, a binary search refines it.",
                         "n + 1 + refine_steps fetches", "features thinner than a linear step are still missed",
                         {"stages/linear.glsl", "stages/binary.glsl", "stages/relief.glsl"}, relief_params, false,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + setup_args(p) + ", " + e.in("view") + ".z, " + e.param("min_steps") + ", " +
                                  e.param("max_steps") + ", " + e.param("refine_steps") + ", " + grads(p) + ", " +
                                  e.out("depth") + ")";
                         }});
  ParallaxSpec pyramidal{"pyramidal", "Pyramidal displacement tracing (maximum pyramid)",
                         "Oh 2006 / Tevs 2008 / Drobot 2009: descend a max pyramid of the bilinear cells, skipping "
                         "nodes the ray passes over, and intersect the bilinear patch exactly at the finest level.",
                         "O(log N) node fetches in open space, + 4 per finest cell visited; bake: max pyramid, O(N^2)",
                         "rays skimming the surface at grazing angles visit many cells (slow); stops short at "
                         "max_iterations", {"stages/pyramidal.glsl"},
                         {iparam("max_iterations", 2048, 16, 8192, "bound on node visits per pixel")}, false,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + setup_args(p) + ", " + p + "tiling, " + p + "offset, " +
                                  e.param("max_iterations") + ", " + e.out("depth") + ")";
                         }};
  pyramidal.prepare = baked("maxpyramid", "RELIEF_PYRAMID", "RELIEF_PYR_WRAP");
  add_parallax_stage(r, pyramidal);
  ParallaxSpec sphere{"sphere", "Sphere tracing (3D distance texture)",
                      "Donnelly 2005: jump through empty space by the distance stored in a 3D texture of cells x "
                      "height slices (Chebyshev distance in voxels, so the texture space's anisotropy is the "
                      "metric), intersecting the bilinear patch exactly in voxels the relief reaches into.",
                      "1 3D fetch per jump + 4 per voxel the relief reaches into; bake: W x H x slices voxels",
                      "memory W*H*slices; many small jumps where the ray skims the surface; stops short at "
                      "max_iterations", {"stages/sphere.glsl"},
                      {iparam("slices", 32, 4, 256, "height slices of the distance texture (its depth resolution)", false),
                       iparam("max_iterations", 2048, 16, 8192, "bound on jumps per pixel")},
                      false,
                      [=](EmitContext& e, const std::string& fn, const std::string& p) {
                        return fn + "(" + setup_args(p) + ", " + p + "tiling, " + p + "offset, " +
                               e.param("max_iterations") + ", " + e.out("depth") + ")";
                      }};
  sphere.prepare = baked("distance3d", "RELIEF_DISTANCE", "RELIEF_SPH_WRAP");
  add_parallax_stage(r, sphere);
  ParallaxSpec cone{"cone", "Cone step mapping (bilinear-safe cones)",
                    "Dummer 2006: step to the boundary of an empty cone with its apex on the surface, with cones "
                    "baked against the bilinear surface (Ban et al. 2024); exact patch intersection near the surface.",
                    "4 fetches per step; bake: cone map by branch and bound over the max pyramid",
                    "conservative cones take many small steps near the surface; stops short at max_iterations",
                    {"stages/cone_step.glsl", "stages/cone.glsl"},
                    {iparam("max_iterations", 2048, 16, 8192, "bound on steps per pixel")}, false,
                    [=](EmitContext& e, const std::string& fn, const std::string& p) {
                      return fn + "(" + setup_args(p) + ", " + p + "tiling, " + p + "offset, " +
                             e.param("max_iterations") + ", " + e.out("depth") + ")";
                    }};
  cone.prepare = baked("conemap", "RELIEF_CONES", "RELIEF_CONE_WRAP");
  add_parallax_stage(r, cone);
  ParallaxSpec relaxed = cone;
  relaxed.id = "relaxed_cone";
  relaxed.title = "Relaxed cone stepping (exact)";
  relaxed.doc = "Policarpo and Oliveira 2007: near the surface, jump to the boundary of a relaxed cone (whose apex rays "
                "enter the surface at most once) and, if the jump crossed the surface, find the first crossing in it "
                "exactly; otherwise take the conservative cone move. Cones baked against the bilinear surface.";
  relaxed.cost = "4 fetches per step, 8 when a relaxed jump is tried, 4 per cell of the final jump; bake: cone map "
                 "plus relaxed ratios (8 directions, a sample per texel, up to 16 texels)";
  relaxed.failure = "a relaxed jump that lands above the surface is wasted (4 fetches); stops short at max_iterations";
  relaxed.files = {"stages/cone_step.glsl", "stages/relaxed_cone.glsl"};
  relaxed.params.push_back(eparam("refine", {"exact", "binary"},
                                  "the crossing inside a relaxed jump: exact (patch walk, never a later crossing) or "
                                  "binary (bisections then the patch: cheaper, may settle on a later crossing)"));
  relaxed.params.push_back(iparam("refine_steps", 6, 1, 32, "bisections when refine = binary"));
  relaxed.prepare = [base = baked("relaxedcone", "RELIEF_CONES", "RELIEF_CONE_WRAP")](EmitContext& e,
                                                                                     std::map<std::string, std::string>& renames) {
    base(e, renames);
    bool binary = e.value("refine").str == "binary";
    renames["RELIEF_RCONE_BINARY"] = binary ? "1" : "0";
    if (binary) renames["RELIEF_RCONE_REFINE_STEPS"] = e.param("refine_steps");
  };
  add_parallax_stage(r, relaxed);
  add_parallax_stage(r, {"pom", "Parallax occlusion mapping",
                         "Tatarchuk 2006: linear search with a step count interpolated between max_steps (grazing) and "
                         "min_steps (head-on) by V.z, then the intersection of the last segment.",
                         "n + 1 fetches, n = round(mix(max_steps, min_steps, V.z))",
                         "misses features thinner than a step (stair-stepping at grazing angles); LOD pops",
                         {"stages/linear.glsl", "stages/pom.glsl"}, search_steps(), false,
                         [=](EmitContext& e, const std::string& fn, const std::string& p) {
                           return fn + "(" + setup_args(p) + ", " + e.in("view") + ".z, " + e.param("min_steps") + ", " +
                                  e.param("max_steps") + ", " + grads(p) + ", " + e.out("depth") + ")";
                         }});
}

void add_normals(Registry& r) {
  NodeType t;
  t.id = "normal_map";
  t.category = "normal";
  t.title = "Normal map";
  t.doc = "Tangent-space normal map: N' = TBN * (2 * tex - 1); OpenGL (+Y up) or DirectX (-Y) green channel.";
  t.inputs = {port("map", PortType::Sampler2D, true, "", "normal texture"),
              port("uv", PortType::Vec2, false, "@uv", "where to sample (the displaced uv)")};
  t.outputs = {port("normal", PortType::Vec3, false, "", "world-space normal")};
  t.params = {fparam("strength", 1.0, 0.0, 8.0, "scales the tangent-space xy"),
              eparam("convention", {"opengl", "directx"}, "green channel convention")};
  t.needs = kNeedTangent;
  t.cost = "1 fetch";
  t.failure_mode = "wrong tangent handedness or green convention flips the lighting";
  t.emit = [](EmitContext& e) {
    e.include_once("common/math.glsl");
    e.include_once("stages/normal_map.glsl");
    e.line("vec3 " + e.out("normal") + " = relief_normal_map(" + e.in("map") + ", " + e.in("uv") + ", relief_TBN, " +
           e.param("strength") + ", " + (e.value("convention").str == "directx" ? "true" : "false") + ");");
  };
  r.add(std::move(t));

  t = {};
  t.id = "normal_from_height";
  t.category = "normal";
  t.title = "Normal from height";
  t.doc = "Normal from central differences of the height field, one texel apart, at level 0.";
  t.inputs = {port("field", PortType::HeightField, true, "", "height field"),
              port("uv", PortType::Vec2, false, "@uv", "where to evaluate (the displaced uv)")};
  t.outputs = {port("normal", PortType::Vec3, false, "", "world-space normal")};
  t.params = {fparam("depth", 0.05, 0.0, 10.0, "height range in uv units (match the parallax depth)"),
              fparam("strength", 1.0, 0.0, 8.0, "scales the slope")};
  t.needs = kNeedTangent;
  t.cost = "4 fetches";
  t.failure_mode = "aliasing on high-frequency maps (level 0, no filtering of the differences)";
  t.emit = [](EmitContext& e) {
    e.include_once("common/math.glsl");
    std::string fn = e.local("relief_normal_from_height");
    std::string field = e.in("field");
    e.include_instance("stages/normal_from_height.glsl",
                       {{"RELIEF_HEIGHT", field}, {"RELIEF_HEIGHT_TEXEL", field + "_texel"}, {"relief_normal_from_height", fn}});
    e.line("vec3 " + e.out("normal") + " = " + fn + "(" + e.in("uv") + ", relief_TBN, " + e.param("depth") + ", " +
           e.param("strength") + ");");
  };
  r.add(std::move(t));
}

void add_bump(Registry& r) {
  NodeType t;
  t.id = "bump";
  t.category = "normal";
  t.title = "Bump mapping";
  t.doc = "Blinn 1978: N' = N - d_u T - d_v B from the height's gradient, by screen-space derivatives or by "
          "forward differences one texel apart.";
  t.inputs = {port("field", PortType::HeightField, true, "", "height field"),
              port("uv", PortType::Vec2, false, "@uv", "where to evaluate (the displaced uv)")};
  t.outputs = {port("normal", PortType::Vec3, false, "", "world-space normal")};
  t.params = {fparam("depth", 0.05, 0.0, 10.0, "height range in uv units"),
              fparam("strength", 1.0, 0.0, 8.0, "scales the gradient"),
              eparam("gradient", {"screen_space", "finite_difference"}, "how the height gradient is taken")};
  t.needs = kNeedTangent;
  t.cost = "1 fetch + derivatives (screen_space) or 3 fetches (finite_difference)";
  t.failure_mode = "screen-space derivatives are blocky at 2x2-quad granularity; no parallax";
  t.emit = [](EmitContext& e) {
    e.include_once("common/math.glsl");
    std::string fn = e.local("relief_bump"), field = e.in("field");
    e.include_instance("stages/bump.glsl", {{"RELIEF_HEIGHT", field},
                                             {"RELIEF_HEIGHT_TEXEL", field + "_texel"},
                                             {"RELIEF_BUMP_SCREEN", e.value("gradient").str == "screen_space" ? "1" : "0"},
                                             {"relief_bump", fn}});
    e.line("vec3 " + e.out("normal") + " = " + fn + "(" + e.in("uv") + ", relief_TBN, " + e.param("depth") + ", " +
           e.param("strength") + ");");
  };
  r.add(std::move(t));
}

void add_shading(Registry& r) {
  NodeType t;
  t.id = "shade";
  t.category = "shading";
  t.title = "Blinn-Phong shading";
  t.doc = "Lights the (perturbed) normal with the scene's directional light.";
  t.inputs = {port("albedo", PortType::Vec3, false, "", "surface colour (base_color when unconnected)"),
              port("normal", PortType::Vec3, false, "@normal", "world-space normal"),
              port("occlusion", PortType::Float, false, "1.0", "ambient occlusion factor"),
              port("shadow", PortType::Float, false, "1.0", "direct-light factor (a parallax stage's self-shadowing)")};
  t.outputs = {port("color", PortType::Vec4, false, "", "shaded colour")};
  t.params = {vparam("base_color", Value::v3(0.8, 0.8, 0.8), 0.0, 1.0, "colour when albedo is unconnected"),
              fparam("ambient", 0.15, 0.0, 1.0, "ambient light"),
              fparam("specular", 0.25, 0.0, 4.0, "specular intensity"),
              fparam("shininess", 32.0, 1.0, 1024.0, "Blinn-Phong exponent")};
  t.needs = kNeedLight | kNeedViewWS | kNeedNormal;
  t.cost = "0 fetches";
  t.failure_mode = "none";
  t.emit = [](EmitContext& e) {
    e.include_once("common/math.glsl");
    e.include_once("stages/shade.glsl");
    std::string albedo = e.connected("albedo") ? e.in("albedo") : e.param("base_color");
    e.line("vec4 " + e.out("color") + " = relief_shade(" + albedo + ", " + e.in("normal") + ", relief_L, relief_V_ws, " +
           e.param("ambient") + ", " + e.param("specular") + ", " + e.param("shininess") + ", " + e.in("occlusion") + ", " + e.in("shadow") + ");");
  };
  r.add(std::move(t));

  t = {};
  t.id = "output";
  t.category = "output";
  t.title = "Material output";
  t.doc = "The fragment colour. Code generation walks the graph from here.";
  t.inputs = {port("color", PortType::Vec4, true, "", "final colour")};
  t.cost = "0 fetches";
  t.failure_mode = "none";
  t.emit = [](EmitContext& e) { e.frag_output(e.in("color")); };
  r.add(std::move(t));
}

// Vertex displacement: the silhouette-correct reference. The vertex shader samples the height field and moves
// a dense mesh along its normals; the fragment chain then shades the real surface at the undisplaced uv.
void add_vertex(Registry& r) {
  NodeType t;
  t.id = "vertex";
  t.category = "displacement";
  t.title = "Vertex displacement (reference)";
  t.doc = "Moves the vertices of a dense mesh along their normals by (1 - h) * depth, sampling the height field "
          "(level 0) in the vertex shader: real geometry, with silhouettes, occlusion and depth, that the "
          "per-pixel methods are compared against. The renderer draws the mesh with `resolution` cells along "
          "each side.";
  t.inputs = {port("field", PortType::HeightField, true, "", "height field from a height node (fed by a texture node)"),
              port("uv", PortType::Vec2, false, "@uv", "texture coordinates: unconnected, or from a texcoord node")};
  t.outputs = {port("uv", PortType::Vec2, false, "", "the surface uv (no shift: the geometry moved)"),
               port("depth", PortType::Float, false, "", "depth fraction d = 1 - h at the fragment"),
               port("shadow", PortType::Float, false, "", "1 (no self-shadowing: a shadow map's job)")};
  t.params = {fparam("depth", 0.05, 0.0, 10.0, "depth of the deepest point (h = 0) below the mesh, in uv units"),
              iparam("resolution", 256, 8, 2048, "cells along each side of the dense mesh (structural)", false)};
  t.needs = kNeedUV | kNeedNormal;
  t.cost = "1 fetch per vertex, resolution^2 * 2 triangles; 0 fetches per pixel for the displacement";
  t.failure_mode = "features smaller than a grid cell are lost (raise resolution); hard mesh edges (the cube) open "
                   "cracks, as each face moves along its own normal";
  t.emit = [](EmitContext& e) {
    e.include_once("common/math.glsl");
    std::string uv = e.in("uv");
    e.displace("field", "uv", e.param("depth"), int(e.value("resolution").num[0]));
    if (e.used("uv")) e.line("vec2 " + e.out("uv") + " = " + uv + ";");
    if (e.used("depth"))
      e.line("float " + e.out("depth") + " = 1.0 - " + e.in("field") + "(" + uv + ", dFdx(" + uv + "), dFdy(" + uv + "));");
    if (e.used("shadow")) e.line("float " + e.out("shadow") + " = 1.0;");
  };
  r.add(std::move(t));
}

}  // namespace

void register_builtin_nodes(Registry& r) {
  add_sources(r);
  add_height(r);
  add_parallax(r);
  add_vertex(r);
  add_normals(r);
  add_bump(r);
  add_shading(r);
}

}  // namespace relief
