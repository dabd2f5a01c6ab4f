#include "core/codegen/interface.hpp"

#include <cmath>

namespace relief {

using json = nlohmann::ordered_json;

namespace {

struct Doc {
  const char* name;
  const char* meaning;
  const char* units;
  const char* reference;  // where the export's reference scene holds its value: a path of keys in `reference`
};
constexpr Doc kSceneDocs[] = {
    {"u_model", "object to world: world position = u_model * vec4(a_position, 1)", "world units", "model"},
    {"u_view_proj", "world to clip space: projection * view (column vectors, column-major)", "clip space", "camera.view_proj"},
    {"u_normal_matrix", "transpose(inverse(mat3(u_model))): object to world for normals", "none", "normal_matrix"},
    {"u_camera_pos", "the eye's position; the view vector is normalize(u_camera_pos - world position), toward the eye", "world units",
     "camera.eye"},
    {"u_light_dir", "unit vector from the surface toward a directional light (not the light's travel direction)", "unit vector, world space",
     "light.direction"},
    {"u_world_per_uv", "world units per uv unit of the mesh: sqrt(world area / uv area) (vertex displacement's depth scale)",
     "world units per uv unit", "world_per_uv"},
};

const char* attribute_meaning(const std::string& name) {
  return name == "a_position" ? "object-space position"
         : name == "a_normal" ? "object-space unit normal N"
         : name == "a_uv"     ? "texture coordinate (u, v); v = 0 is the bottom row of every image"
                              : "xyz: object-space unit tangent T = dP/du; w: handedness, B = w * cross(N, T)";
}

}  // namespace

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

json interface_json(const GeneratedShader& s) {
  json m = json::object();
  json attrs = json::array();
  for (const auto& a : s.attributes)
    attrs.push_back({{"name", a.name}, {"type", a.glsl_type}, {"location", a.location}, {"meaning", attribute_meaning(a.name)}});
  m["attributes"] = attrs;
  json scene = json::array(), material = json::array();
  for (const auto& u : s.uniforms) {
    if (u.scene) {
      json j = {{"name", u.name}, {"type", u.glsl_type}};
      for (const auto& d : kSceneDocs)
        if (u.name == d.name) {
          j["meaning"] = d.meaning;
          j["units"] = d.units;
          j["reference"] = d.reference;
        }
      scene.push_back(j);
      continue;
    }
    json j = {{"name", u.name}, {"type", u.glsl_type}, {"node", u.node}, {"param", u.param},
              {"default", value_json(u.def)}, {"value", value_json(u.value)}};
    if (u.def.kind == ParamKind::Int) j["range"] = json::array({std::llround(u.min), std::llround(u.max)});
    else if (u.def.kind != ParamKind::Bool) j["range"] = json::array({u.min, u.max});
    material.push_back(j);
  }
  m["scene_uniforms"] = scene;
  m["uniforms"] = material;
  json samplers = json::array();
  for (const auto& smp : s.samplers) {
    json j = {{"name", smp.name}, {"type", std::string(glsl_type(smp.type))}, {"node", smp.node}};
    j["binding"] = {{"gl_unit", smp.binding}, {"spirv_set", 1}, {"spirv_binding", smp.binding + kFirstSamplerBinding},
                    {"hlsl_texture", "t" + std::to_string(smp.binding + kFirstSamplerBinding)},
                    {"hlsl_sampler", "s" + std::to_string(smp.binding + kFirstSamplerBinding)}};
    samplers.push_back(j);
  }
  m["samplers"] = samplers;
  m["writes_depth"] = s.writes_depth;
  return m;
}

}  // namespace relief
