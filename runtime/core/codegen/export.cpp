#include "core/codegen/export.hpp"

#include <nlohmann/json.hpp>
#include <system_error>

#include "core/util/atomic_file.hpp"

namespace relief {

using json = nlohmann::ordered_json;

json value_json(const Value& v) {
  switch (v.kind) {
    case ParamKind::Float: return v.num[0];
    case ParamKind::Int: return static_cast<long long>(v.num[0]);
    case ParamKind::Bool: return v.num[0] != 0.0;
    case ParamKind::Vec2: return json::array({v.num[0], v.num[1]});
    case ParamKind::Vec3: return json::array({v.num[0], v.num[1], v.num[2]});
    case ParamKind::Vec4: return json::array({v.num[0], v.num[1], v.num[2], v.num[3]});
    default: return v.str;
  }
}

std::string manifest_json(const GeneratedShader& s, const std::string& basename) {
  json m = json::object();
  m["target"] = std::string(to_string(s.target));
  json files = json::object();
  if (s.target == Target::Vulkan) {
    files["vertex"] = basename + ".vert.spv";
    files["fragment"] = basename + ".frag.spv";
    files["vertex_source"] = basename + ".vert";
    files["fragment_source"] = basename + ".frag";
  } else {
    files["vertex"] = basename + ".vert";
    files["fragment"] = basename + ".frag";
  }
  m["files"] = files;
  json attrs = json::array();
  for (const auto& a : s.attributes) attrs.push_back({{"name", a.name}, {"type", a.glsl_type}, {"location", a.location}});
  m["attributes"] = attrs;
  json scene = json::array(), material = json::array();
  for (const auto& u : s.uniforms) {
    if (u.scene) {
      scene.push_back({{"name", u.name}, {"type", u.glsl_type}});
      continue;
    }
    json j = {{"name", u.name}, {"type", u.glsl_type}, {"node", u.node}, {"param", u.param},
              {"default", value_json(u.def)}, {"value", value_json(u.value)}};
    if (u.def.kind != ParamKind::Bool) j["range"] = json::array({u.min, u.max});
    material.push_back(j);
  }
  if (s.target == Target::Vulkan) {
    m["scene_block"] = {{"set", 0}, {"binding", kSceneBlockBinding}, {"name", "ReliefScene"}, {"layout", "std140"}};
    m["material_block"] = {{"set", 1}, {"binding", kMaterialBlockBinding}, {"name", "ReliefMaterial"}, {"layout", "std140"}};
  }
  m["scene_uniforms"] = scene;
  m["uniforms"] = material;
  json samplers = json::array();
  for (const auto& smp : s.samplers) {
    json j = {{"name", smp.name}, {"type", std::string(glsl_type(smp.type))}, {"node", smp.node},
              {"texture", smp.texture}, {"wrap", smp.wrap}};
    if (smp.bake >= 0) j["baked"] = s.bakes[smp.bake].kind;  // bake it from `texture` (relief bake)
    if (s.target == Target::Vulkan) {
      j["set"] = 1;
      j["binding"] = smp.binding + kFirstSamplerBinding;
    } else {
      j["unit"] = smp.binding;
    }
    samplers.push_back(j);
  }
  m["samplers"] = samplers;
  m["writes_depth"] = s.writes_depth;
  return m.dump(2) + "\n";
}

ExportResult export_material(const Graph& g, const std::string& file, Target target,
                             const std::filesystem::path& dir, const std::string& basename) {
  ExportResult r;
  CodegenResult gen = generate(g, target, file);
  r.diagnostics = gen.diagnostics;
  if (!gen.shader) return r;
  const GeneratedShader& s = *gen.shader;
  ShaderCheck check = check_shader(s);
  for (const auto& d : check.diagnostics)
    if (d.severity == "error") r.errors.push_back(format_with_context(d, s));
  if (!check.ok) return r;

  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    r.errors.push_back(dir.string() + ": cannot create the export folder: " + ec.message());
    return r;
  }
  auto write = [&](const std::string& name, std::string_view bytes) {
    std::string err;
    auto path = dir / name;
    if (!write_file_atomic(path, bytes, &err)) {
      r.errors.push_back(err);
      return false;
    }
    r.files.push_back(path);
    return true;
  };
  auto spv_bytes = [](const std::vector<uint32_t>& words) {
    return std::string_view(reinterpret_cast<const char*>(words.data()), words.size() * sizeof(uint32_t));
  };
  bool ok = write(basename + ".vert", s.vertex.text) && write(basename + ".frag", s.fragment.text);
  if (ok && target == Target::Vulkan)
    ok = write(basename + ".vert.spv", spv_bytes(check.spirv_vertex)) &&
         write(basename + ".frag.spv", spv_bytes(check.spirv_fragment));
  if (ok) ok = write(basename + ".json", manifest_json(s, basename));
  r.ok = ok;
  return r;
}

}  // namespace relief
