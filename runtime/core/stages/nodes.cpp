// The node types written in C++: sources, the height fetch, vertex displacement, shading and the output, with
// their ports, parameters (type, default, range, live or structural), requirements, cost model, failure mode and
// the GLSL each emits. The parallax and normal stages declare themselves in their own files
// (shaders/stages/*.glsl, read by stage_decl.cpp).
#include <functional>
#include <map>
#include <string>

#include "core/model/registry.hpp"
#include "core/stages/stage_decl.hpp"
#include "core/stages/stage_text.hpp"

namespace relief {

namespace {

using stage_text::depth_param;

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
  t.family = Family::Source;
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
  t.family = Family::Source;
  t.title = "Texture coordinates";
  t.doc = "The mesh's UV, tiled and offset: uv * tiling + offset.";
  t.outputs = {port("uv", PortType::Vec2, false, "", "transformed uv")};
  t.params = {vparam("tiling", Value::v2(1, 1), -1000, 1000, "repetitions per mesh UV unit"),
              vparam("offset", Value::v2(0, 0), -1000, 1000, "uv offset")};
  t.needs = kNeedUV;
  t.cost = "0 fetches";
  t.failure_mode = "none";
  t.emit = [](EmitContext& e) {
    e.line(ShaderStage::Fragment, "vec2 " + e.out("uv") + " = relief_uv * " + e.param("tiling") + " + " + e.param("offset") + ";");
  };
  r.add(std::move(t));

  t = {};
  t.id = "sample";
  t.family = Family::Source;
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
    e.line(ShaderStage::Fragment, "vec4 " + v + " = texture(" + e.in("map") + ", " + e.in("uv") + ");");
    if (e.used("rgba")) e.line(ShaderStage::Fragment, "vec4 " + e.out("rgba") + " = " + v + ";");
    if (e.used("rgb")) e.line(ShaderStage::Fragment, "vec3 " + e.out("rgb") + " = " + v + ".rgb;");
    if (e.used("r")) e.line(ShaderStage::Fragment, "float " + e.out("r") + " = " + v + ".r;");
  };
  r.add(std::move(t));
}

void add_height(Registry& r) {
  static const std::vector<std::string> kChannels = {"r", "g", "b", "a"};
  NodeType t;
  t.id = "height";
  t.family = Family::Height;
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
    e.include_once(ShaderStage::Fragment, "common/math.glsl");
    std::string fn = e.out("field");
    std::string tex = e.in("map");
    e.include_instance(ShaderStage::Fragment, "stages/height.glsl",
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
      e.line(ShaderStage::Fragment, "float " + e.out("height") + " = " + fn + "(" + uv + ", dFdx(" + uv + "), dFdy(" + uv + "));");
    }
  };
  r.add(std::move(t));
}

void add_shading(Registry& r) {
  NodeType t;
  t.id = "shade";
  t.family = Family::Shading;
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
    e.include_once(ShaderStage::Fragment, "common/math.glsl");
    e.include_once(ShaderStage::Fragment, "stages/shade.glsl");
    std::string albedo = e.connected("albedo") ? e.in("albedo") : e.param("base_color");
    e.line(ShaderStage::Fragment, "vec4 " + e.out("color") + " = relief_shade(" + albedo + ", " + e.in("normal") + ", relief_L, relief_V_ws, " +
           e.param("ambient") + ", " + e.param("specular") + ", " + e.param("shininess") + ", " + e.in("occlusion") + ", " + e.in("shadow") + ");");
  };
  r.add(std::move(t));

  t = {};
  t.id = "output";
  t.family = Family::Output;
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
  t.family = Family::Displacement;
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
  t.params = {depth_param(0.05, "depth of the deepest point (h = 0) below the mesh, in uv units"),
              iparam("resolution", 256, 8, 2048, "cells along each side of the dense mesh (structural)", false)};
  t.needs = kNeedUV | kNeedNormal;
  t.cost = "1 fetch per vertex, resolution^2 * 2 triangles; 0 fetches per pixel for the displacement";
  t.failure_mode = "features smaller than a grid cell are lost (raise resolution); hard mesh edges (the cube) open "
                   "cracks, as each face moves along its own normal";
  t.emit = [](EmitContext& e) {
    e.include_once(ShaderStage::Fragment, "common/math.glsl");
    std::string uv = e.in("uv");
    // The vertex shader: h at the vertex (level 0), and the move along the normal. depth is in the stage's uv
    // units; vertex_uv gives the world size of one of them (through a texcoord node, 1 / tiling mesh uv units).
    auto vuv = e.vertex_uv("uv");
    if (!vuv || !e.vertex_field("field") || !e.dense_mesh(int(e.value("resolution").num[0]))) return;
    e.require(kNeedDisplacement | kNeedNormal | kNeedUV);
    e.line(ShaderStage::Vertex, "// node " + std::to_string(e.node_id()) + ": vertex displacement along the normal by (1 - h) * depth");
    e.line(ShaderStage::Vertex, "float relief_h = " + e.in("field") + "(" + vuv->uv + ", vec2(0.0), vec2(0.0));");
    e.line(ShaderStage::Vertex, "vec3 relief_n = relief_safe_normalize(u_normal_matrix * a_normal, vec3(0.0, 0.0, 1.0));");
    e.line(ShaderStage::Vertex, "pos_ws.xyz -= relief_n * ((1.0 - relief_h) * " + e.param("depth") + " * " + vuv->world_per_uv + ");");
    if (e.used("uv")) e.line(ShaderStage::Fragment, "vec2 " + e.out("uv") + " = " + uv + ";");
    if (e.used("depth"))
      e.line(ShaderStage::Fragment, "float " + e.out("depth") + " = 1.0 - " + e.in("field") + "(" + uv + ", dFdx(" + uv + "), dFdy(" + uv + "));");
    if (e.used("shadow")) e.line(ShaderStage::Fragment, "float " + e.out("shadow") + " = 1.0;");
  };
  r.add(std::move(t));

  // The lecture's other frame for displacement: a model-space offset per texel, added to the position.
  t = {};
  t.id = "vertex_vector";
  t.family = Family::Displacement;
  t.title = "Vector displacement (object space)";
  t.doc = "Moves the vertices of a dense mesh by a model-space offset read from a vector displacement map, "
          "offset = rgb * scale + bias (level 0, in the vertex shader): new position = old position + offset. "
          "Right where every texel belongs to one place of the mesh and the mesh does not deform; wrong on "
          "repeated or mirrored uvs and on deforming meshes (docs/FRAMES.md).";
  t.inputs = {port("map", PortType::Sampler2D, true, "", "vector displacement texture (RGB = model-space offset)"),
              port("uv", PortType::Vec2, false, "@uv", "texture coordinates: unconnected, or from a texcoord node")};
  t.outputs = {port("uv", PortType::Vec2, false, "", "the surface uv (no shift: the geometry moved)")};
  t.params = {fparam("scale", 1.0, -100.0, 100.0, "offset = rgb * scale + bias, in model units (8-bit maps: 2 s, bias -s)"),
              fparam("bias", 0.0, -100.0, 100.0, "added after the scale, in model units"),
              iparam("resolution", 256, 8, 2048, "cells along each side of the dense mesh (structural)", false)};
  t.needs = kNeedUV | kNeedNormal;
  t.cost = "1 fetch per vertex, resolution^2 * 2 triangles; 0 fetches per pixel";
  t.failure_mode = "repeated, mirrored or overlapping uvs tear the surface apart; a deforming mesh keeps the "
                   "rest pose's offsets; features smaller than a grid cell are lost";
  t.emit = [](EmitContext& e) {
    auto vuv = e.vertex_uv("uv");
    if (!vuv || !e.vertex_sampler("map") || !e.dense_mesh(int(e.value("resolution").num[0]))) return;
    e.require(kNeedNormal | kNeedUV);
    e.line(ShaderStage::Vertex, "// node " + std::to_string(e.node_id()) + ": object-space vector displacement, position += offset");
    e.line(ShaderStage::Vertex, "vec3 relief_offset_os = textureLod(" + e.in("map") + ", " + vuv->uv + ", 0.0).rgb * " + e.param("scale") +
                  " + " + e.param("bias") + ";");
    e.line(ShaderStage::Vertex, "pos_ws.xyz += mat3(u_model) * relief_offset_os;");
    if (e.used("uv")) e.line(ShaderStage::Fragment, "vec2 " + e.out("uv") + " = " + e.in("uv") + ";");
  };
  r.add(std::move(t));
}

}  // namespace

void register_builtin_nodes(Registry& r) {
  add_sources(r);
  add_height(r);
  add_vertex(r);
  add_shading(r);
}

}  // namespace relief
