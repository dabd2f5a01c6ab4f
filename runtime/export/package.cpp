#include "export/package.hpp"

#include <spirv_cross/spirv_cross_c.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

#include "bake/bake.hpp"
#include "core/util/atomic_file.hpp"
#include "core/codegen/codegen.hpp"
#include "core/codegen/dialect.hpp"
#include "core/codegen/interface.hpp"
#include "core/codegen/glsl_check.hpp"
#include "core/geometry/mesh.hpp"
#include "core/model/reference_scene.hpp"
#include "core/truth/reference.hpp"
#include "core/model/registry.hpp"
#include "io/image_io.hpp"
#include "relief_embedded_caster_frag.hpp"
#include "relief_embedded_caster_vert.hpp"
#include "relief_embedded_schema.hpp"
#include "relief_embedded_threejs.hpp"

namespace relief {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::string_view to_string(PackageTarget t) {
  switch (t) {
    case PackageTarget::GLSL450: return "glsl450";
    case PackageTarget::GLES300: return "gles300";
    case PackageTarget::SPIRV: return "spirv";
    case PackageTarget::HLSL: return "hlsl";
    case PackageTarget::ThreeJS: return "threejs";
  }
  return "glsl450";
}

std::optional<PackageTarget> package_target_from_string(std::string_view s) {
  for (PackageTarget t : all_package_targets())
    if (s == to_string(t)) return t;
  if (s == "vulkan") return PackageTarget::SPIRV;
  if (s == "three") return PackageTarget::ThreeJS;
  return std::nullopt;
}

std::vector<PackageTarget> all_package_targets() {
  return {PackageTarget::GLSL450, PackageTarget::GLES300, PackageTarget::SPIRV, PackageTarget::HLSL, PackageTarget::ThreeJS};
}

namespace {

json mat_json(const glm::mat4& m) {
  json a = json::array();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a.push_back(m[c][r]);
  return a;
}
json vec_json(const glm::vec3& v) { return json::array({v.x, v.y, v.z}); }


// std140 size and alignment of the types Relief declares in its blocks.
std::pair<int, int> std140(const std::string& type) {
  if (type == "float" || type == "int" || type == "bool") return {4, 4};
  if (type == "vec2") return {8, 8};
  if (type == "vec3") return {12, 16};
  if (type == "vec4") return {16, 16};
  if (type == "mat3") return {48, 16};
  if (type == "mat4") return {64, 16};
  return {16, 16};
}

json block_json(const std::vector<UniformInfo>& list, const char* name, int set, int binding) {
  json members = json::array();
  int offset = 0;
  for (const auto& u : list) {
    auto [size, align] = std140(u.glsl_type);
    offset = (offset + align - 1) / align * align;
    json m = {{"name", u.name}, {"type", u.glsl_type}, {"offset", offset}};
    if (u.glsl_type == "mat3") m["note"] = "three vec4 columns (std140): pad each column to 16 bytes";
    members.push_back(m);
    offset += size;
  }
  int size = (offset + 15) / 16 * 16;
  return {{"name", name}, {"set", set}, {"binding", binding}, {"layout", "std140"}, {"size", size}, {"members", members}};
}

std::string stage_role(const Graph& g, int texture_node) {
  const Registry& reg = Registry::instance();
  std::string role;
  for (const auto& l : g.links) {
    if (l.from.node != texture_node) continue;
    const Node* to = g.find(l.to.node);
    if (!to) continue;
    // A height fetch or a displacement reads heights; a normal stage in the tangent frame reads a tangent-space
    // normal map (an object-space one is data); a colour sample, colour.
    const NodeType* t = reg.find(to->type);
    Family f = t ? t->family : Family::Source;
    std::string r = f == Family::Height || f == Family::Displacement ? "height"
                    : f == Family::Normal && (t->needs & kNeedTangent) ? "normal"
                    : to->type == "sample"                              ? "color"
                                                                        : "data";
    if (role.empty() || role == r) role = r;
    else role = "data";  // read several ways: raw data
  }
  return role.empty() ? "data" : role;
}

// A file name for a copied texture: its own name, made unique within the package.
std::string unique_name(std::string name, std::set<std::string>& taken) {
  std::string stem = fs::path(name).stem().string(), ext = fs::path(name).extension().string();
  for (int k = 2; taken.count(name); ++k) name = stem + "_" + std::to_string(k) + ext;
  taken.insert(name);
  return name;
}

bool to_hlsl(const std::vector<uint32_t>& spirv, std::string* out, std::string* error) {
  spvc_context ctx = nullptr;
  if (spvc_context_create(&ctx) != SPVC_SUCCESS) {
    *error = "SPIRV-Cross: cannot create a context";
    return false;
  }
  spvc_parsed_ir ir = nullptr;
  spvc_compiler comp = nullptr;
  spvc_compiler_options opts = nullptr;
  const char* text = nullptr;
  bool ok = spvc_context_parse_spirv(ctx, spirv.data(), spirv.size(), &ir) == SPVC_SUCCESS &&
            spvc_context_create_compiler(ctx, SPVC_BACKEND_HLSL, ir, SPVC_CAPTURE_MODE_TAKE_OWNERSHIP, &comp) == SPVC_SUCCESS &&
            spvc_compiler_create_compiler_options(comp, &opts) == SPVC_SUCCESS &&
            spvc_compiler_options_set_uint(opts, SPVC_COMPILER_OPTION_HLSL_SHADER_MODEL, 50) == SPVC_SUCCESS &&
            spvc_compiler_install_compiler_options(comp, opts) == SPVC_SUCCESS &&
            spvc_compiler_compile(comp, &text) == SPVC_SUCCESS;
  if (ok) *out = text;
  else *error = std::string("SPIRV-Cross: ") + spvc_context_get_last_error_string(ctx);
  spvc_context_destroy(ctx);
  return ok;
}

// The shadow caster around the displacement include: a depth-only pass from the light's view that writes the
// displaced depth, so that the relief casts its shape into a shadow map.
// The target's spelling of the caster's preamble, uniforms and varyings (core/codegen/dialect.hpp), as the
// material's own shaders have it.
std::string lines_of(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

std::string caster_version(Target t) { return lines_of(Dialect::of(t).preamble()); }

std::string caster_uniforms(Target t) {
  return lines_of(Dialect::of(t).uniforms({{"mat4", "u_model"}, {"mat4", "u_view_proj"}, {"mat3", "u_normal_matrix"}, {"vec4", "u_light_pos"}},
                                          0, 0, "ReliefCaster"));
}

std::string caster_varyings(Target t, const char* dir) {
  const char* names[][2] = {{"vec3", "v_pos_ws"}, {"vec3", "v_normal_ws"}, {"vec2", "v_uv"}, {"vec4", "v_tangent_ws"}};
  std::string s;
  for (int i = 0; i < 4; ++i) s += Dialect::of(t).varying(i, dir, names[i][0], names[i][1]) + "\n";
  return s;
}

// The caster's sources (runtime/export/shadow_caster.vert.in and .frag.in, embedded at build time) with the target's
// version, uniforms and varyings in place.
std::string fill(std::string text, const std::vector<std::pair<std::string, std::string>>& values) {
  for (const auto& [key, value] : values) {
    size_t at = text.find(key);
    if (at != std::string::npos) text.replace(at, key.size(), value);
  }
  return text;
}

std::string caster_vertex(Target t) {
  return caster_version(t) + fill(kShadowCasterVertex, {{"@UNIFORMS@", caster_uniforms(t)}, {"@VARYINGS@", caster_varyings(t, "out")}});
}

std::string caster_fragment(Target t, const std::string& include, bool clip) {
  const char* discard = "    if (any(lessThan(r.uv, vec2(0.0))) || any(greaterThan(r.uv, vec2(1.0)))) discard;\n";
  // The include last: its text is not searched for the other keys.
  return caster_version(t) + fill(kShadowCasterFragment, {{"@UNIFORMS@", caster_uniforms(t)},
                                                          {"@VARYINGS@", caster_varyings(t, "in")},
                                                          {"@CLIP@", clip ? discard : ""},
                                                          {"@INCLUDE@", include}});
}

StageCode code(std::string text) {
  StageCode c;
  c.text = std::move(text);
  return c;
}

std::string js_string(const std::string& s) { return json(s).dump(); }

// The three.js module: a RawShaderMaterial factory over the GLSL ES 3.00 shaders, the textures wired from the
// package's files and the scene uniforms from a three.js camera and mesh.
std::string threejs_module(const GeneratedShader& es, const json& manifest, const std::string& source) {
  auto strip_version = [](const std::string& t) {
    auto nl = t.find('\n');
    return t.rfind("#version", 0) == 0 && nl != std::string::npos ? t.substr(nl + 1) : t;
  };
  json m = {{"attributes", manifest["attributes"]}, {"uniforms", manifest["uniforms"]},
            {"samplers", manifest["samplers"]}, {"reference", manifest["reference"]}};
  std::ostringstream o;
  o << "// Generated by Relief from " << source << ". Do not edit: regenerate with `relief export`.\n"
    << "// A three.js (r150 or later, WebGL2) module: the material as a RawShaderMaterial over the GLSL ES 3.00 shaders,\n"
    << "// its textures loaded from the package's files, and the scene uniforms taken from a three.js camera and mesh.\n"
    << "// Usage (docs/EXPORT.md):\n"
    << "//   import * as relief from './material.js';\n"
    << "//   const material = await relief.createMaterial();        // loads ../textures and ../baked beside this file\n"
    << "//   const mesh = new THREE.Mesh(relief.prepareGeometry(geometry), material);\n"
    << "//   relief.attach(mesh, { lightDir: new THREE.Vector3(-0.55, -0.45, 0.7) });  // updates the scene uniforms per draw\n"
    << "import * as THREE from 'three';\n"
    << "import { EXRLoader } from 'three/addons/loaders/EXRLoader.js';\n\n"
    << "export const manifest = " << m.dump(1) << ";\n\n"
    << "export const vertexShader = " << js_string(strip_version(es.vertex.text)) << ";\n\n"
    << "export const fragmentShader = " << js_string(strip_version(es.fragment.text)) << ";\n\n"
    << kThreejsModule;
  return o.str();
}

}  // namespace

// The export runs as named steps over one plan (docs/EXPORT.md): plan the targets, build and check the shaders
// (with the displacement include and the shadow caster), cross-compile HLSL, gather the textures and bakes, build
// the manifest, and write the package. Nothing is written before every earlier step has succeeded.
namespace {

struct Built {
  Target target;
  GeneratedShader shader;
  ShaderCheck check;
  std::optional<GeneratedShader> include;  // the displacement-only include
  std::optional<GeneratedShader> caster;   // the shadow caster around it
  ShaderCheck caster_check;
};

struct FileOut { std::string rel; std::string bytes; std::optional<Image> image; std::vector<std::string> channels; bool png = false; int bits = 8; };

struct Plan {
  const Graph& g;
  const std::string& file;
  const PackageOptions& options;
  PackageResult& r;
  std::string base;
  std::vector<Target> gen_targets;   // the generator's targets the package's targets need
  std::vector<Built> built;          // in gen_targets' order
  int displace_node = -1;            // the node the include and the caster are written for
  bool displace_clip = false, no_include = false;
  std::map<std::string, std::string> hlsl;  // file name -> text
  std::vector<FileOut> files;        // textures and bakes
  std::set<std::string> taken;       // file names used in the package
  std::map<std::string, std::string> copied;  // resolved source -> package path
  json samplers = json::array();
  json manifest = json::object();
  std::string js;
  std::vector<std::string> earlier_files;  // what an earlier export in the folder listed (package-relative paths)

  bool wants(PackageTarget t) const {
    return std::find(options.targets.begin(), options.targets.end(), t) != options.targets.end();
  }
  const Built* find_built(Target t) const {
    for (const auto& b : built)
      if (b.target == t) return &b;
    return nullptr;
  }
  const Built& first() const { return built.front(); }
};

// 1. The generator's targets the package needs: GLSL 4.50, GLSL ES 3.00 (also for three.js), Vulkan (for SPIR-V
// and HLSL).
bool plan_targets(Plan& p) {
  bool want_gl = p.wants(PackageTarget::GLSL450), want_es = p.wants(PackageTarget::GLES300) || p.wants(PackageTarget::ThreeJS);
  bool want_vk = p.wants(PackageTarget::SPIRV) || p.wants(PackageTarget::HLSL);
  if (want_gl) p.gen_targets.push_back(Target::GLSL450);
  if (want_es) p.gen_targets.push_back(Target::GLES300);
  if (want_vk) p.gen_targets.push_back(Target::Vulkan);
  if (p.gen_targets.empty()) {
    p.r.errors.push_back("no target to export");
    return false;
  }
  return true;
}

// 2a. The displacement the material ends with: a parallax node whose uv feeds no other reachable parallax node (in
// a chain, the last one). Several independent ones: the first, with a note.
void find_displacement(Plan& p, const GeneratedShader& shader) {
  const Graph& g = p.g;
  const Registry& reg = Registry::instance();
  std::vector<int> last;
  for (int id : shader.nodes) {
    const Node* n = g.find(id);
    const NodeType* nt = n ? reg.find(n->type) : nullptr;
    if (!nt || nt->family != Family::Parallax) continue;
    bool feeds = false;
    for (const auto& l : g.links)
      if (l.from.node == id)
        if (const Node* to = g.find(l.to.node); to && std::find(shader.nodes.begin(), shader.nodes.end(), to->id) != shader.nodes.end())
          if (const NodeType* tt = reg.find(to->type); tt && tt->family == Family::Parallax) feeds = true;
    if (!feeds) last.push_back(id);
  }
  if (last.empty()) return;
  p.displace_node = last.front();
  const Value* clip = g.param(*g.find(p.displace_node), "silhouette_clip");
  p.displace_clip = clip && clip->num[0] != 0;
  if (last.size() > 1)
    p.r.notes.push_back("note: " + std::to_string(last.size()) + " independent parallax nodes; the displacement include and the "
                        "shadow caster are node " + std::to_string(p.displace_node) + "'s");
}

// 2b. The include and the caster are extras: a stage that cannot be written as a function (a user stage reading the
// fragment's own varyings) costs them, not the export.
void build_include(Plan& p, Built& b) {
  Target t = b.target;
  CodegenOptions io;
  io.include_node = p.displace_node;
  CodegenResult inc = generate(p.g, t, p.file, io);
  GeneratedShader caster;
  std::string why;
  if (inc.shader) {
    caster.target = t;
    caster.vertex = code(caster_vertex(t));
    caster.fragment = code(caster_fragment(t, inc.shader->fragment.text, p.displace_clip));
    b.caster_check = check_shader(caster);
    for (const auto& d : b.caster_check.diagnostics)
      if (d.severity == "error" && why.empty()) why = format_with_context(d, caster);
  } else {
    for (const auto& d : inc.diagnostics) why += format(d);
  }
  if (inc.shader && b.caster_check.ok) {
    b.include = std::move(*inc.shader);
    b.caster = std::move(caster);
  } else {
    p.no_include = true;
    for (auto& other : p.built) other.include.reset(), other.caster.reset();
    p.r.notes.push_back("warning: node " + std::to_string(p.displace_node) + " cannot be written as the displacement include (" +
                        std::string(to_string(t)) + ": " + why + "); the package has no _displace and _shadow files");
  }
}

// 2. Every target's shaders, checked by glslang before anything is written.
bool build_shaders(Plan& p) {
  for (Target t : p.gen_targets) {
    CodegenResult gen = generate(p.g, t, p.file);
    p.r.diagnostics = gen.diagnostics;
    if (!gen.shader) return false;
    Built b{t, std::move(*gen.shader), {}, {}, {}, {}};
    b.check = check_shader(b.shader);
    for (const auto& d : b.check.diagnostics)
      if (d.severity == "error") p.r.errors.push_back(p.file + ": " + std::string(to_string(t)) + ": " + format_with_context(d, b.shader));
    if (!b.check.ok) return false;
    if (p.displace_node < 0 && !p.no_include) find_displacement(p, b.shader);
    if (p.displace_node >= 0 && !p.no_include) build_include(p, b);
    p.built.push_back(std::move(b));
  }
  return true;
}

// 3. HLSL from the SPIR-V, checked by glslang's HLSL front end.
bool cross_compile(Plan& p) {
  if (!p.wants(PackageTarget::HLSL)) return true;
  PackageResult& r = p.r;
  const std::string& file = p.file;
  const std::string& base = p.base;
  auto& hlsl = p.hlsl;
  const Built* vk = p.find_built(Target::Vulkan);
  struct Unit { std::string name; const std::vector<uint32_t>* words; bool fragment; };
  std::vector<Unit> units = {{base + ".vert.hlsl", &vk->check.spirv_vertex, false},
                             {base + ".frag.hlsl", &vk->check.spirv_fragment, true}};
  if (vk->caster) {
    units.push_back({base + "_shadow.vert.hlsl", &vk->caster_check.spirv_vertex, false});
    units.push_back({base + "_shadow.frag.hlsl", &vk->caster_check.spirv_fragment, true});
  }
  for (const auto& u : units) {
    std::string text, err;
    if (!to_hlsl(*u.words, &text, &err)) {
      r.errors.push_back(file + ": hlsl/" + u.name + ": " + err);
      return false;
    }
    std::vector<ShaderDiagnostic> diags;
    if (!check_hlsl(text, u.fragment, &diags)) {
      for (const auto& d : diags) r.errors.push_back(file + ": hlsl/" + u.name + ":" + std::to_string(d.line) + ": " + d.message);
      return false;
    }
    hlsl[u.name] = "// Generated by Relief: SPIRV-Cross from the SPIR-V target, shader model 5.0 (docs/EXPORT.md).\n" + text;
  }
  return true;
}

// 4a. A sampler of a baked structure: baked (or read from the cache) from its height texture, written as EXR.
bool gather_bake(Plan& p, const SamplerInfo& smp, json& j) {
  const Graph& g = p.g;
  PackageResult& r = p.r;
  const std::string& file = p.file;
  const Built& first = p.first();
  auto& files = p.files;
  auto& taken = p.taken;
  const PackageOptions& options = p.options;
    const BakeInfo& bi = first.shader.bakes[smp.bake];
    std::string err;
    auto img = load_image(smp.resolved, &err);
    if (!img) {
      r.errors.push_back(file + ": node " + std::to_string(bi.texture_node) + " (texture): " + err);
      r.io_error = true;
      return false;
    }
    HeightSampler hs = HeightSampler::from_graph(g, bi.height_node, &*img);
    BakeResult br;
    if (!bake(bi, hs, &br, &err, options.use_bake_cache)) {
      r.errors.push_back(file + ": node " + std::to_string(bi.stage) + ": bake failed: " + err);
      return false;
    }
    std::string rel = "baked/" + unique_name(smp.name + ".exr", taken);
    r.notes.push_back(rel + ": " + bi.kind + " of node " + std::to_string(bi.stage) + " (" + (br.from_cache ? "from the cache" : "baked") + ")");
    // Channel names every EXR reader takes: Y for one channel, R G B (A) otherwise; two channels get a zero B, so
    // that readers which want RGB (three.js's EXRLoader) read them too.
    int used = br.image.channels;
    if (used == 2) {
      Image padded(br.image.width, br.image.height, 3);
      for (size_t i = 0; i < size_t(br.image.width) * br.image.height; ++i) {
        padded.pixels[i * 3] = br.image.pixels[i * 2];
        padded.pixels[i * 3 + 1] = br.image.pixels[i * 2 + 1];
      }
      br.image = std::move(padded);
    }
    int channels = br.image.channels;
    std::vector<std::string> names = channels == 1 ? std::vector<std::string>{"Y"} : std::vector<std::string>{"R", "G", "B", "A"};
    names.resize(channels);
    const Node* hn = g.find(bi.height_node);
    json mapping = json::object();
    for (const char* p : {"channel", "invert", "scale", "bias"})
      if (const Value* v = hn ? g.param(*hn, p) : nullptr) mapping[p] = value_json(*v);
    std::string tex_rel;
    json invalidated = json::array({"the height texture's texels", "node " + std::to_string(bi.height_node) + " channel",
                                    "node " + std::to_string(bi.height_node) + " invert"});
    for (const auto& u : first.shader.uniforms)
      if (u.node == bi.height_node && (u.param == "scale" || u.param == "bias")) invalidated.push_back(u.name);
    invalidated.push_back("node " + std::to_string(bi.texture_node) + " wrap");
    if (bi.type().volume) invalidated.push_back("node " + std::to_string(bi.stage) + " slices");
    int layers = br.depth;
    // What it was baked from: the texture node's file (and its sampler, when the shader samples it too).
    json from = {{"texture_node", bi.texture_node}, {"height_node", bi.height_node}, {"source", smp.texture}};
    for (const auto& other : first.shader.samplers)
      if (other.node == bi.texture_node && other.bake < 0) from["texture_sampler"] = other.name;
    j["file"] = rel;
    j["role"] = "baked";
    j["color_space"] = "linear";
    j["format"] = {{"file", "openexr"}, {"channels", channels}, {"used_channels", used}, {"channel_names", names}, {"sample", "float32"},
                   {"gl_internal_format", channels == 1 ? "R32F" : channels == 2 ? "RG32F" : channels == 3 ? "RGB32F" : "RGBA32F"},
                   // ES 3.0 has the same float formats; read with texelFetch they need no filtering and no mips
                   {"gles_internal_format", channels == 1 ? "R32F" : channels == 2 ? "RG32F" : channels == 3 ? "RGB32F" : "RGBA32F"},
                   {"width", br.image.width}, {"height", br.image.height / layers}};
    if (channels == 3) j["format"]["pad_alpha"] = 1.0;  // as for images: the alpha a four-channel texture adds
    j["filter"] = {{"min", "nearest"}, {"mag", "nearest"}};
    j["mips"] = "none";  // one level, read with texelFetch
    j["wrap"] = "clamp";
    j["baked"] = {{"kind", bi.kind},
                  {"layers", layers},
                  {"layout", bi.type().layout},
                  {"from", from},
                  {"mapping", mapping},
                  {"source_wrap", bi.wrap},
                  {"invalidated_by", invalidated}};
    if (bi.type().volume) j["baked"]["slices"] = bi.slices;
    files.push_back({rel, {}, std::move(br.image), names});
  return true;
}

// 4b. A sampler of an image: copied once per source file (other formats converted to PNG or EXR).
bool gather_image(Plan& p, const SamplerInfo& smp, json& j) {
  const Graph& g = p.g;
  PackageResult& r = p.r;
  const std::string& file = p.file;
  auto& copied = p.copied;
  auto& files = p.files;
  auto& taken = p.taken;
  // An image: copied once per source file.
  std::string key = smp.resolved.lexically_normal().string();
  std::string err;
  // Decoded through Relief's own reader first: what relief render refuses (truncated files, deep or multi-part
  // EXRs, more than four channels, over-large images) the export refuses too.
  std::optional<Image> decoded = load_image(smp.resolved, &err);
  auto info = decoded ? read_image_info(smp.resolved, &err) : std::nullopt;
  if (!info || info->channels < 1 || info->channels > 4) {
    if (info) err = smp.resolved.string() + ": " + std::to_string(info->channels) + " channels; a texture has 1 to 4";
    r.errors.push_back(file + ": node " + std::to_string(smp.node) + " (texture): " + err);
    r.io_error = true;
    return false;
  }
  bool keep = info->format == "png" || info->format == "openexr";
  bool as_exr = info->format == "openexr" || info->is_float;
  std::string rel;
  if (auto it = copied.find(key); it != copied.end()) {
    rel = it->second;
  } else {
    std::string name = smp.resolved.filename().string();
    if (!keep) name = smp.resolved.stem().string() + (as_exr ? ".exr" : ".png");
    rel = "textures/" + unique_name(name, taken);
    copied[key] = rel;
    if (keep) {
      std::ifstream in(smp.resolved, std::ios::binary);
      std::ostringstream bytes;
      if (in) bytes << in.rdbuf();
      if (!in || in.bad() || !bytes || bytes.str().empty()) {
        r.errors.push_back(file + ": node " + std::to_string(smp.node) + " (texture): " + smp.resolved.string() + ": cannot read");
        r.io_error = true;
        return false;
      }
      files.push_back({rel, bytes.str(), std::nullopt, {}});
    } else {
      std::optional<Image>& img = decoded;
      std::vector<std::string> names = {"R", "G", "B", "A"};
      names.resize(std::clamp(img->channels, 1, 4));
      files.push_back({rel, {}, std::move(*img), names, !as_exr, info->bits > 8 ? 16 : 8});
      r.notes.push_back(rel + ": converted from " + smp.resolved.string());
    }
  }
  std::string role = stage_role(g, smp.node);
  int channels = std::clamp(info->channels, 1, 4);
  int bits = keep ? info->bits : as_exr ? 32 : (info->bits > 8 ? 16 : 8);
  const char* kUnorm8[] = {"R8", "RG8", "RGB8", "RGBA8"};
  const char* kUnorm16[] = {"R16", "RG16", "RGB16", "RGBA16"};
  const char* kFloat[] = {"R32F", "RG32F", "RGB32F", "RGBA32F"};
  j["file"] = rel;
  j["role"] = role;
  j["color_space"] = role == "color" ? "srgb" : "linear";
  j["decode"] = "none: sample the stored values (a UNORM format, never an sRGB one), as Relief does for every texture";
  j["format"] = {{"file", as_exr ? "openexr" : "png"}, {"channels", channels}, {"bits", bits},
                 {"gl_internal_format", as_exr ? kFloat[channels - 1] : bits > 8 ? kUnorm16[channels - 1] : kUnorm8[channels - 1]},
                 {"gles_internal_format", as_exr || bits > 8 ? (channels == 3 ? "RGBA32F" : kFloat[channels - 1]) : kUnorm8[channels - 1]},
                 {"width", info->width}, {"height", info->height}};
  // Where a texture holds more channels than the file (three channels as RGBA32F under ES, or RGBA8 where a
  // Vulkan device samples no RGB8): the alpha added, as GL reads a missing alpha.
  if (channels == 3) j["format"]["pad_alpha"] = 1.0;
  if (channels == 1) j["format"]["swizzle"] = "rrr1";  // a one-channel image reads as grey: r, g and b the value, a 1
  j["filter"] = {{"min", "linear_mipmap_linear"}, {"mag", "linear"}};
  j["mips"] = "generate";  // the full chain from level 0, as glGenerateMipmap makes it; fetched with textureGrad
  j["wrap"] = smp.wrap;
  j["source"] = smp.texture;
  return true;
}

// 4. Textures and bakes, read and made in memory first.
bool gather_assets(Plan& p) {
  const json bound = interface_json(p.first().shader)["samplers"];  // name, type, node, binding
  for (size_t i = 0; i < p.first().shader.samplers.size(); ++i) {
    const SamplerInfo& smp = p.first().shader.samplers[i];
    json j = bound[i];
    if (!(smp.bake >= 0 ? gather_bake(p, smp, j) : gather_image(p, smp, j))) return false;
    p.samplers.push_back(j);
  }
  return true;
}

// 5a. The targets' section: each target's files, language, clip depth and (SPIR-V, HLSL) blocks.
json targets_json(const Plan& p) {
  const std::string& base = p.base;
  auto find_built = [&](Target t) { return p.find_built(t); };
  json targets = json::object();
  // The std140 blocks of the SPIR-V (and HLSL) shaders: the material's two, and the caster's own, whose material
  // block holds only the displacement's uniforms (the include's), at their own offsets.
  auto add_blocks = [&](json& t, const Built& vk) {
    auto split = [](const std::vector<UniformInfo>& all, std::vector<UniformInfo>* scene, std::vector<UniformInfo>* material) {
      for (const auto& u : all) (u.scene ? *scene : *material).push_back(u);
    };
    std::vector<UniformInfo> scene, material;
    split(vk.shader.uniforms, &scene, &material);
    t["blocks"] = json::array({block_json(scene, "ReliefScene", 0, kSceneBlockBinding),
                               block_json(material, "ReliefMaterial", 1, kMaterialBlockBinding)});
    if (vk.caster) {
      std::vector<UniformInfo> cu, unused, displacement;
      for (auto [n, ty] : {std::pair{"u_model", "mat4"}, {"u_view_proj", "mat4"}, {"u_normal_matrix", "mat3"}, {"u_light_pos", "vec4"}}) {
        UniformInfo u;
        u.name = n;
        u.glsl_type = ty;
        cu.push_back(u);
      }
      split(vk.include->uniforms, &unused, &displacement);
      t["shadow_blocks"] = json::array({block_json(cu, "ReliefCaster", 0, 0),
                                        block_json(displacement, "ReliefMaterial", 1, kMaterialBlockBinding)});
      t["displacement_block"] = block_json(displacement, "ReliefMaterial", 1, kMaterialBlockBinding);
    }
  };
  for (PackageTarget pt : p.options.targets) {
    std::string tn(to_string(pt));
    json t = json::object();
    auto shaders_of = [&](const Built& b, const std::string& folder, const std::string& ext) {
      t["vertex"] = folder + "/" + base + ".vert" + ext;
      t["fragment"] = folder + "/" + base + ".frag" + ext;
      if (b.caster) {
        t["displacement_include"] = folder + "/" + base + "_displace.glsl";
        t["shadow_vertex"] = folder + "/" + base + "_shadow.vert" + ext;
        t["shadow_fragment"] = folder + "/" + base + "_shadow.frag" + ext;
      }
    };
    if (pt == PackageTarget::GLSL450) {
      shaders_of(*find_built(Target::GLSL450), tn, "");
      t["language"] = "GLSL 4.50 core: plain uniforms, samplers on texture units (layout(binding))";
      t["clip_depth"] = "[-1, 1] (GL's default); set RELIEF_DEPTH_ZERO_TO_ONE true in the shaders under glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE)";
      t["reference_needs"] = {{"api", "OpenGL 4.5 core"}, {"extensions", json::array()},
                              {"why", "the reference scene's 4-sample RGBA32F target, R16 and float textures and their mips are core"}};
    } else if (pt == PackageTarget::GLES300) {
      shaders_of(*find_built(Target::GLES300), tn, "");
      t["language"] = "GLSL ES 3.00 (OpenGL ES 3.0, WebGL2): plain uniforms; samplers have no binding: set each sampler uniform to its unit";
      t["clip_depth"] = "[-1, 1]";
      t["reference_needs"] = {
          {"api", "OpenGL ES 3.0"},
          {"extensions", json::array({"GL_EXT_color_buffer_float", "GL_OES_texture_float_linear"})},
          {"why", "GL_EXT_color_buffer_float: the reference scene renders into RGBA32F with 4 samples (a float colour buffer, "
                  "multisampled: check glGetInternalformativ(GL_RENDERBUFFER, GL_RGBA32F, GL_SAMPLES) lists 4) and generating "
                  "the mips of a float texture renders into it; GL_OES_texture_float_linear: the 16-bit and float images go up as "
                  "R32F..RGBA32F (gles_internal_format) and are sampled with linear filtering and mips. Without them draw into "
                  "RGBA8 and store those images as 8 bits: the image then differs from relief render's"}};
    } else if (pt == PackageTarget::SPIRV) {
      const Built& vk = *find_built(Target::Vulkan);
      shaders_of(vk, tn, ".spv");
      t["vertex_source"] = tn + "/" + base + ".vert";
      t["fragment_source"] = tn + "/" + base + ".frag";
      if (vk.caster) {
        t["shadow_vertex_source"] = tn + "/" + base + "_shadow.vert";
        t["shadow_fragment_source"] = tn + "/" + base + "_shadow.frag";
      }
      t["language"] = "SPIR-V 1.0 for Vulkan 1.0 and GL_ARB_gl_spirv, entry point main; bindings unique across sets";
      json spec_modules = json::array();
      if (vk.shader.writes_depth) spec_modules.push_back(tn + "/" + base + ".frag.spv");
      if (vk.caster) spec_modules.push_back(tn + "/" + base + "_shadow.frag.spv");
      t["specialization_constants"] = json::array({{{"id", 0}, {"name", "RELIEF_DEPTH_ZERO_TO_ONE"}, {"type", "bool"}, {"default", true},
                                                    {"modules", spec_modules},
                                                    {"meaning", "clip-space depth is [0, 1] (Vulkan): specialize to false under GL_ARB_gl_spirv "
                                                                "unless glClipControl selects GL_ZERO_TO_ONE"}}});
      add_blocks(t, vk);
      t["clip_depth"] = "RELIEF_DEPTH_ZERO_TO_ONE (specialization constant 0)";
      t["reference_needs"] = {
          {"api", "Vulkan 1.0, or OpenGL 4.5 with GL_ARB_gl_spirv (core in 4.6)"},
          {"extensions", json::array({"GL_ARB_gl_spirv (under OpenGL only)"})},
          {"why", "under OpenGL the modules load through glShaderBinary and glSpecializeShader. In Vulkan the formats the "
                  "samplers name must be sampled with linear filtering, and three-channel ones (R8G8B8, R16G16B16, "
                  "R32G32B32) are optional there: pad them to four channels with pad_alpha; R16_UNORM where the device "
                  "filters it, else R32_SFLOAT. Vulkan's clip depth is [0, 1]: the reference's GL matrices go in with "
                  "z' = (z + w) / 2 (docs/EXPORT.md, SPIR-V)"}};
    } else if (pt == PackageTarget::HLSL) {
      t["vertex"] = tn + "/" + base + ".vert.hlsl";
      t["fragment"] = tn + "/" + base + ".frag.hlsl";
      if (find_built(Target::Vulkan)->caster) {
        t["shadow_vertex"] = tn + "/" + base + "_shadow.vert.hlsl";
        t["shadow_fragment"] = tn + "/" + base + "_shadow.frag.hlsl";
      }
      t["language"] = "HLSL shader model 5.0 (SPIRV-Cross from the SPIR-V), entry point main";
      t["registers"] = "cbuffer ReliefScene : b0, ReliefMaterial : b1 (the SPIR-V blocks' layout); each sampler's texture at t<spirv_binding> "
                       "and its SamplerState at s<spirv_binding>; vertex inputs TEXCOORD<location>";
      t["clip_depth"] = "[0, 1] (D3D): RELIEF_DEPTH_ZERO_TO_ONE defaults to true (SPIRV_CROSS_CONSTANT_ID_0)";
      add_blocks(t, *find_built(Target::Vulkan));  // the cbuffers hold the SPIR-V blocks' bytes
    } else {
      t["module"] = tn + "/" + base + ".js";
      t["language"] = "an ES module for three.js r150+ (WebGL2): RawShaderMaterial over the GLSL ES 3.00 shaders";
      t["imports"] = json::array({"three", "three/addons/loaders/EXRLoader.js"});
    }
    targets[tn] = t;
  }
  return targets;
}

// 5b. Attributes, the scene's and the material's uniforms (core/codegen/interface), the samplers with their images.
void interface_part(const Plan& p, json& m) {
  json i = interface_json(p.first().shader);
  i["samplers"] = p.samplers;
  m.update(i);
}

// 5c'. The shadow caster: the program's own sampler units, its uniforms by name with where the manifest holds each
// value (a path of keys from its root), and the shadow reference scene: a directional light over the plane and an orthographic map
// around it, in which the depths the caster writes, unprojected, lie on the height field (tests/export_test.sh's
// caster check).
json shadow_caster_json(const json& samplers) {
  glm::vec3 L = glm::normalize(glm::vec3(-0.5f, -0.3f, 0.81f));
  glm::mat4 view = glm::lookAt(3.0f * L, glm::vec3(0.0f), glm::vec3(0, 1, 0));
  glm::mat4 proj = glm::ortho(-1.2f, 1.2f, -1.2f, 1.2f, 1.0f, 5.0f);
  const char* ref = "displacement.shadow_caster.reference.";
  auto u = [&](const char* name, const char* type, const char* meaning, std::string where) {
    return json{{"name", name}, {"type", type}, {"meaning", meaning}, {"reference", where}};
  };
  return {
      {"note", "a depth-only program around the displacement include (the targets' shadow_vertex and shadow_fragment)"},
      {"samplers", samplers},
      {"uniforms", json::array({u("u_model", "mat4", "object to world, as the material's", "reference.model"),
                                u("u_view_proj", "mat4", "the light's world to clip: its projection * view", std::string(ref) + "view_proj"),
                                u("u_normal_matrix", "mat3", "transpose(inverse(mat3(u_model)))", "reference.normal_matrix"),
                                u("u_light_pos", "vec4", "w = 0: the unit direction toward a directional light; w = 1: the light's position",
                                  std::string(ref) + "light_pos")})},
      {"material_uniforms", "displacement.uniforms: set each to its `value` in uniforms (the SPIR-V caster: shadow_blocks)"},
      {"reference", {{"map_size", 512},
                     {"depth_format", "DEPTH_COMPONENT32F"},
                     {"clear_depth", 1.0},
                     {"light_direction", vec_json(L)},
                     {"light_pos", json::array({L.x, L.y, L.z, 0.0f})},
                     {"view", mat_json(view)},
                     {"projection", mat_json(proj)},
                     {"view_proj", mat_json(proj * view)},
                     {"projection_kind", "orthographic, half-size 1.2 around the plane, near 1, far 5, from 3 * light_direction "
                                         "looking at the origin, up +y (glm::lookAt, glm::ortho): clip depth [-1, 1]"},
                     {"check", "draw the reference mesh with the caster into a map_size x map_size depth target cleared to "
                               "clear_depth, no colour; each texel with depth < 1, unprojected through the inverse of view_proj, "
                               "lies on the height field (displacement.height_field): within 3% of the depth for over 80% of the "
                               "texels on the plane, none below its floor"}}}};
}

// 5c. The displacement include and the shadow caster: the function, its uniforms, samplers and height field.
json displacement_json(const Plan& p) {
  const Graph& g = p.g;
  const Built& first = p.first();
  int displace_node = p.displace_node;
  bool displace_clip = p.displace_clip;
  const Node* n = g.find(displace_node);
  json du = json::array(), ds = json::array();
  for (const auto& u : first.include->uniforms)
    if (!u.scene) du.push_back(u.name);
  for (const auto& s : first.include->samplers)
    ds.push_back({{"name", s.name}, {"gl_unit", s.binding}, {"spirv_binding", s.binding + kFirstSamplerBinding}});
  // The height field the stage traces, for hosts that need it on the CPU too (collision, the test host's checks).
  json height = json::object();
  for (const auto& l : g.links)
    if (l.to.node == displace_node && l.to.port == "field")
      if (const Node* hn = g.find(l.from.node)) {
        height["node"] = hn->id;
        for (const char* p : {"channel", "invert", "scale", "bias", "tiling", "offset"})
          if (const Value* v = g.param(*hn, p)) height[p] = value_json(*v);
        for (const auto& l2 : g.links)
          if (l2.to.node == hn->id && l2.to.port == "map")
            for (const auto& s : first.shader.samplers)
              if (s.node == l2.from.node && s.bake < 0) height["sampler"] = s.name;
      }
  for (const char* p : {"depth", "reference_plane"})
    if (const Value* v = g.param(*n, p)) height[p] = value_json(*v);
  // The stage's uv: the mesh's, or a texcoord node's uv * tiling + offset.
  height["uv_tiling"] = json::array({1.0, 1.0});
  height["uv_offset"] = json::array({0.0, 0.0});
  if (const Link* l = g.link_into({displace_node, "uv"}))
    if (const Node* t = g.find(l->from.node); t && t->type == "texcoord") {
      height["uv_tiling"] = value_json(*g.param(*t, "tiling"));
      height["uv_offset"] = value_json(*g.param(*t, "offset"));
    }
  return {
      {"node", displace_node},
      {"method", n->type},
      {"function", "ReliefDisplacement relief_displace(vec2 uv, vec3 view_ts, vec3 light_ts, vec2 uv_dx, vec2 uv_dy)"},
      {"returns", {{"uv", "the displaced uv, in the stage's uv (a texcoord node's tiling applied)"},
                   {"depth", "depth fraction of the hit, 0 top surface .. 1 floor"},
                   {"offset", "distance of the hit behind the polygon along the view ray, in the mesh's uv units: times world "
                              "units per mesh uv unit, move the position by -V_ws * offset for the pixel depth offset"},
                   {"shadow", "self-shadowing toward light_ts: 1 lit .. 0 shadowed (1 when the stage's self_shadow is off)"}}},
      {"uniforms", du},
      {"samplers", ds},
      {"height_field", height},
      {"silhouette_clip", displace_clip},
      {"shadow_caster", shadow_caster_json(ds)}};
}

// 5d. The conventions a host must follow.
json conventions_json() {
  return {
      {"texture_rows", "every image file is stored as image files are, top row first; texel row 0 (t = 0, v = 0) is the file's LAST "
                       "row: flip the rows on upload (three.js: flipY = true), for the baked EXR files too"},
      {"uv_origin", "uv (0, 0) is texture coordinate (0, 0): the bottom-left corner of the image as viewed; u to the right, v up"},
      {"texel_centres", "texel (i, j) is centred at ((i + 0.5) / W, (j + 0.5) / H)"},
      {"tangent_frame", "per vertex T = dP/du (a_tangent.xyz) and handedness w (a_tangent.w): B = w * cross(N, T), so mirrored uvs "
                        "give w = -1; N is the vertex normal; the fragment shader orthonormalises T against N"},
      {"tangent_space", "x along +u, y along +v, z along the normal; vectors go into it as X_ts = transpose(TBN) * X_ws"},
      {"normal_maps", "tangent space, OpenGL green (+y = +v)"},
      {"view_vector", "from the surface toward the eye: V = normalize(u_camera_pos - world position)"},
      {"light_vector", "u_light_dir is a unit vector from the surface toward a directional light"},
      {"matrices", "column vectors, column-major storage: clip = u_view_proj * u_model * vec4(a_position, 1)"},
      {"world", "right-handed; the reference scene has +z up"},
      {"heights", "h in [0, 1], 1 the top surface; a stage's depth is in uv units (0.05 = 5% of the uv square)"},
      {"color", "no colour management: textures are sampled as stored (UNORM formats, no sRGB decode) and the colour is written as "
                "computed into a UNORM target (no sRGB encode); the lighting happens on the stored values"},
      {"depth_offset", "the displaced depth is written through RELIEF_DEPTH_ZERO_TO_ONE: false for GL's [-1, 1] clip depth, true "
                       "for [0, 1] (Vulkan, D3D, glClipControl)"},
      {"faces", "counter-clockwise front faces, back faces culled"}};
}

// 5e. The reference scene of `relief render`: the image a host reproduces.
json reference_json(const Plan& p) {
  const Built& first = p.first();
  ReferenceScene ref;
  glm::mat4 view = ref.view(), proj = ref.projection();
  // The plane relief render draws: make_mesh's (8 x 8 cells), or the vertex stage's dense one.
  int cells = first.shader.displacement ? std::clamp(first.shader.displacement->resolution, 8, 2048)
                                        : int(std::lround(std::sqrt(double(make_mesh(MeshKind::Plane).vertices.size())))) - 1;
  return {
      {"note", "the scene of `relief render` with its defaults: this image is what tests/export_test.sh compares hosts against"},
      {"image", {{"width", ref.width}, {"height", ref.height}, {"samples", ref.samples},
                 {"color_format", "RGBA32F"}, {"depth_format", "DEPTH_COMPONENT24"},
                 {"resolve", "blit to a single-sample RGBA32F target, nearest; no per-sample shading"},
                 {"clear_color", json::array({0, 0, 0, 0})}, {"clear_depth", 1.0},
                 {"background", vec_json(ref.background)},
                 {"composite", "in float, from the resolved RGBA32F render (premultiplied by coverage over the transparent clear): "
                               "final = clamp(rgb + (1 - alpha) * background, 0, 1), rounded to 8 bits, written as an opaque PNG"}}},
      {"camera", {{"eye", vec_json(ref.eye())}, {"target", vec_json(glm::vec3(0.0f))}, {"up", vec_json(glm::vec3(0, 0, 1))},
                  {"fov_y_deg", ref.fov}, {"aspect", float(ref.width) / float(ref.height)}, {"near", ref.near}, {"far", ref.far},
                  {"view_angle_deg", ref.view_angle}, {"azimuth_deg", ref.azimuth}, {"distance", ref.distance},
                  {"view", mat_json(view)}, {"projection", mat_json(proj)}, {"view_proj", mat_json(proj * view)},
                  {"projection_kind", "OpenGL perspective (glm::perspective): clip depth [-1, 1]"}}},
      {"light", {{"direction", vec_json(ref.light)}, {"kind", "directional; direction points toward the light"}}},
      {"model", mat_json(glm::mat4(1.0f))},
      {"normal_matrix", json::array({1, 0, 0, 0, 1, 0, 0, 0, 1})},
      {"world_per_uv", 2.0},
      {"mesh", {{"kind", "plane"},
                {"cells", cells},
                {"vertices", "(cells + 1)^2 vertices, vertex k = j * (cells + 1) + i for i, j in 0..cells: u = i / cells, v = j / cells, "
                             "position ((u - 0.5) * 2, (v - 0.5) * 2, 0), normal (0, 0, 1), uv (u, v), tangent (1, 0, 0, 1)"},
                {"triangles", "per cell (i, j), with a = j * (cells + 1) + i, b = a + 1, c = a + cells + 1, d = c + 1: (a, b, d) and (a, d, c)"},
                {"size", 2.0}}},
      {"state", {{"depth_test", "less"}, {"cull", "back"}, {"front_face", "ccw"}, {"blend", "none"}}}};
}

// 5. The manifest.
void build_manifest(Plan& p) {
  const Graph& g = p.g;
  const std::string& file = p.file;
  const std::string& base = p.base;
  const Built& first = p.first();
  json& m = p.manifest;
  m["format"] = "relief-export";
  m["version"] = kManifestVersion;
  m["schema"] = base + ".schema.json";
  m["material"] = {{"name", g.name}, {"source", file}};
  m["targets"] = targets_json(p);
  interface_part(p, m);
  if (first.include) m["displacement"] = displacement_json(p);
  if (first.shader.displacement)
    m["vertex_displacement"] = {{"node", first.shader.displacement->stage},
                                {"mesh_cells", std::clamp(first.shader.displacement->resolution, 8, 2048)},
                                {"note", "the vertex shader moves vertices: draw a mesh about this dense (cells per side of its uv domain)"}};
  m["conventions"] = conventions_json();
  m["reference"] = reference_json(p);
}

// The files a manifest lists, relative to its folder: every target's shaders and module, each sampler's file, the
// schema. Only plain relative paths inside the folder count (an edited manifest cannot point the clean-up elsewhere).
std::vector<std::string> listed_files(const json& m) {
  std::vector<std::string> out;
  auto add = [&](const json& v) {
    if (!v.is_string()) return;
    fs::path rel = fs::path(v.get<std::string>()).lexically_normal();
    if (rel.empty() || rel.is_absolute() || *rel.begin() == "..") return;
    out.push_back(rel.generic_string());
  };
  if (m.contains("schema")) add(m["schema"]);
  if (m.contains("targets") && m["targets"].is_object())
    for (const auto& [name, t] : m["targets"].items())
      if (t.is_object())
        for (const char* key : {"vertex", "fragment", "vertex_source", "fragment_source", "displacement_include", "shadow_vertex",
                                "shadow_fragment", "shadow_vertex_source", "shadow_fragment_source", "module"})
          if (t.contains(key)) add(t[key]);
  if (m.contains("samplers") && m["samplers"].is_array())
    for (const auto& smp : m["samplers"])
      if (smp.is_object() && smp.contains("file")) add(smp["file"]);
  return out;
}

// The material's file and every texture it reads, resolved: what an export must never overwrite or remove.
std::vector<fs::path> source_files(const Plan& p) {
  std::error_code ec;
  std::vector<fs::path> out;
  if (fs::exists(p.file, ec)) out.push_back(fs::weakly_canonical(p.file, ec));
  for (const auto& smp : p.first().shader.samplers) out.push_back(fs::weakly_canonical(smp.resolved, ec));
  return out;
}

// 6b. After a package is written over an earlier one: the earlier manifest's files that the new one does not list
// are removed, and the folders that leaves empty. Nothing the earlier manifest did not list is touched.
void remove_stale(Plan& p, const fs::path& dir) {
  std::error_code ec;
  std::set<std::string> now;
  for (const auto& f : p.r.files) now.insert(f.lexically_relative(dir).lexically_normal().generic_string());
  // Never the material or one of its textures (an earlier export may have listed a file the material now reads),
  // and never a file that resolves outside the folder (a linked folder inside it).
  const fs::path root = fs::weakly_canonical(dir, ec);
  const std::vector<fs::path> sources = source_files(p);
  for (const auto& rel : p.earlier_files) {
    if (now.count(rel) || rel == p.base + ".json") continue;
    fs::path path = dir / rel;
    if (!fs::is_regular_file(fs::symlink_status(path, ec))) continue;
    fs::path real = fs::weakly_canonical(path, ec);
    fs::path inside = real.lexically_relative(root);
    if (ec || inside.empty() || *inside.begin() == ".." || std::find(sources.begin(), sources.end(), real) != sources.end()) continue;
    if (fs::remove(path, ec)) p.r.notes.push_back("removed " + rel + " (the earlier export's; the new manifest does not list it)");
    for (fs::path d = path.parent_path(); d != dir && d.lexically_relative(dir).string() != ".."; d = d.parent_path())
      if (!fs::is_empty(d, ec) || !fs::remove(d, ec)) break;
  }
}

// 6a. Where the package may go: a new or empty folder or an earlier export, never over the material or its textures.
bool check_destination(Plan& p, const fs::path& dir) {
  PackageResult& r = p.r;
  const std::string& base = p.base;
  const auto& files = p.files;
  std::error_code ec;
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec)) {
    bool earlier = false;
    std::ifstream old(dir / (base + ".json"));
    if (old) {
      json prev = json::parse(old, nullptr, false);
      // Any JSON may sit there (a material named like the manifest, {"format": 1}): only a manifest's string counts.
      const json* f = prev.is_object() && prev.contains("format") ? &prev["format"] : nullptr;
      earlier = f && f->is_string() && f->get<std::string>() == "relief-export";
      if (earlier) p.earlier_files = listed_files(prev);
    }
    if (!earlier) {
      r.errors.push_back(dir.string() + ": the folder holds other files and no earlier export (" + base +
                         ".json): export into a new or empty folder");
      r.io_error = true;
      return false;
    }
  }
  {
    const std::vector<fs::path> sources = source_files(p);
    auto clashes = [&](const std::string& rel) {
      fs::path out = fs::weakly_canonical(dir / rel, ec);
      return std::find(sources.begin(), sources.end(), out) != sources.end();
    };
    std::vector<std::string> outputs = {base + ".json", base + ".schema.json"};
    for (const auto& f : files) outputs.push_back(f.rel);
    for (const auto& o : outputs)
      if (clashes(o)) {
        r.errors.push_back((dir / o).string() + ": would overwrite the material or one of its textures: export into another folder");
        r.io_error = true;
        return false;
      }
  }
  return true;
}

// 6. Every file written atomically, the manifest last.
bool write_package(Plan& p, const fs::path& dir) {
  PackageResult& r = p.r;
  const std::string& base = p.base;
  auto& files = p.files;
  auto find_built = [&](Target t) { return p.find_built(t); };
  const auto& hlsl = p.hlsl;
  const std::string& js = p.js;
  const json& m = p.manifest;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    r.errors.push_back(dir.string() + ": cannot create the export folder: " + ec.message());
    r.io_error = true;
    return false;
  }
  auto write = [&](const std::string& rel, std::string_view bytes) {
    std::string err;
    fs::path path = dir / rel;
    fs::create_directories(path.parent_path(), ec);
    if (!write_file_atomic(path, bytes, &err)) {
      r.errors.push_back(err);
      r.io_error = true;
      return false;
    }
    r.files.push_back(path);
    return true;
  };
  auto spv = [](const std::vector<uint32_t>& w) {
    return std::string_view(reinterpret_cast<const char*>(w.data()), w.size() * sizeof(uint32_t));
  };
  for (PackageTarget pt : p.options.targets) {
    std::string tn(to_string(pt));
    bool ok = true;
    if (pt == PackageTarget::GLSL450 || pt == PackageTarget::GLES300 || pt == PackageTarget::SPIRV) {
      const Built& b = *find_built(pt == PackageTarget::GLSL450 ? Target::GLSL450 : pt == PackageTarget::GLES300 ? Target::GLES300 : Target::Vulkan);
      ok = write(tn + "/" + base + ".vert", b.shader.vertex.text) && write(tn + "/" + base + ".frag", b.shader.fragment.text);
      if (ok && b.caster)
        ok = write(tn + "/" + base + "_displace.glsl", b.include->fragment.text) &&
             write(tn + "/" + base + "_shadow.vert", b.caster->vertex.text) && write(tn + "/" + base + "_shadow.frag", b.caster->fragment.text);
      if (ok && pt == PackageTarget::SPIRV) {
        ok = write(tn + "/" + base + ".vert.spv", spv(b.check.spirv_vertex)) && write(tn + "/" + base + ".frag.spv", spv(b.check.spirv_fragment));
        if (ok && b.caster)
          ok = write(tn + "/" + base + "_shadow.vert.spv", spv(b.caster_check.spirv_vertex)) &&
               write(tn + "/" + base + "_shadow.frag.spv", spv(b.caster_check.spirv_fragment));
      }
    } else if (pt == PackageTarget::HLSL) {
      for (const auto& [name, text] : hlsl) ok = ok && write(tn + "/" + name, text);
    } else {
      ok = write(tn + "/" + base + ".js", js);
    }
    if (!ok) return false;
  }
  for (auto& f : files) {
    if (!f.image) {
      if (!write(f.rel, f.bytes)) return false;
      continue;
    }
    std::string err;
    fs::path path = dir / f.rel;
    fs::create_directories(path.parent_path(), ec);
    bool ok = f.png ? save_png(path, *f.image, &err, f.bits) : save_exr(path, *f.image, f.channels, &err);
    if (!ok) {
      r.errors.push_back(err);
      r.io_error = true;
      return false;
    }
    r.files.push_back(path);
  }
  if (!write(base + ".schema.json", kExportManifestSchema)) return false;
  if (!write(base + ".json", m.dump(2) + "\n")) return false;
  return true;
}

}  // namespace

PackageResult export_package(const Graph& g, const std::string& file, const fs::path& dir, const PackageOptions& options) {
  PackageResult r;
  Plan p{g, file, options, r, options.basename};
  if (!plan_targets(p) || !build_shaders(p) || !cross_compile(p) || !gather_assets(p)) return r;
  build_manifest(p);
  // The three.js module, from the manifest (it embeds the sampler files and reference scene).
  if (p.wants(PackageTarget::ThreeJS)) p.js = threejs_module(p.find_built(Target::GLES300)->shader, p.manifest, file);
  if (!check_destination(p, dir) || !write_package(p, dir)) return r;
  remove_stale(p, dir);
  r.ok = true;
  return r;
}

}  // namespace relief
