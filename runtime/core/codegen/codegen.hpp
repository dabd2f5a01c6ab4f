// Code generation: a graph becomes a vertex and a fragment shader for one target, plus the manifest of
// what the shader expects (uniforms, samplers, attributes) and a map from generated lines to nodes.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/model/bake_kind.hpp"
#include "core/util/diagnostics.hpp"
#include "core/model/graph.hpp"
#include "core/model/registry.hpp"

namespace relief {

enum class Target { GLSL450, GLES300, Vulkan };  // Vulkan: GLSL 4.50 for SPIR-V (uniform blocks, sets)
std::string_view to_string(Target t);
std::optional<Target> target_from_string(std::string_view s);  // glsl450, gles300, spirv

struct UniformInfo {
  std::string name;       // GLSL name
  std::string glsl_type;
  bool scene = false;     // set by the renderer (camera, light) rather than by the material
  int node = -1;          // material uniforms: the node and parameter they come from
  std::string param;
  Value value;            // the material's current value
  Value def;
  double min = 0, max = 0;
};

struct SamplerInfo {
  std::string name;
  PortType type = PortType::Sampler2D;
  int node = -1;
  std::string param;
  std::string texture;              // as written in the material
  std::filesystem::path resolved;   // absolute path
  std::string wrap = "repeat";
  int binding = 0;                  // texture unit (GL) / binding in set 1 (Vulkan: binding + kFirstSamplerBinding)
  int bake = -1;                    // index into GeneratedShader::bakes for baked structures
};

// A structure a reachable stage needs baked from a height map (the renderer, `relief bake`).
struct BakeInfo {
  std::string kind;         // a BakeKind's name: "maxpyramid", "distance3d", "conemap", "relaxedcone"
  int stage = -1;           // the stage that samples it
  int height_node = -1;     // the height node whose mapping (channel, invert, scale, bias) it bakes
  int texture_node = -1;    // the texture node holding the height map
  std::string sampler;      // the sampler's name
  std::string wrap;
  int slices = 0;           // distance3d: height slices
  // distance3d read as 8 bits per voxel: an RGBA8 3D texture of W x H x (ceil(slices / 4) + 1) texels, slice k's
  // distance in channel k % 4 of layer k / 4, and in the last layer the bytes of each texel height's float (little
  // endian, R the lowest), so the heights stay exact (pack_distance_volume in bake/bake.hpp). Else R32F.
  bool packed = false;
  const BakeKind& type() const { return *find_bake_kind(kind); }  // codegen only makes known kinds
  int layers() const { return type().layers(slices); }            // of the baked image (the depth rule)
};

// Vertex displacement (the `vertex` stage): the renderer draws a dense version of the mesh.
struct DisplaceInfo {
  int stage = -1;
  int height_node = -1;
  int texture_node = -1;
  int resolution = 256;  // cells along each side of the mesh's parameter domain
};

struct AttributeInfo {
  std::string name;
  std::string glsl_type;
  int location = 0;
};

// Where a generated line came from: a node (and the shaders/ file and line, for included code).
struct LineOrigin {
  int node = -1;
  std::string file;   // relative to shaders/, empty for generator-written lines
  int file_line = 0;
};

struct StageCode {
  std::string text;
  std::vector<LineOrigin> lines;  // lines[i] is line i + 1
  const LineOrigin* origin(int line) const {
    return line >= 1 && line <= static_cast<int>(lines.size()) ? &lines[line - 1] : nullptr;
  }
};

struct GeneratedShader {
  Target target = Target::GLSL450;
  StageCode vertex, fragment;
  std::vector<UniformInfo> uniforms;
  std::vector<SamplerInfo> samplers;
  std::vector<AttributeInfo> attributes;
  std::vector<BakeInfo> bakes;  // empty unless a reachable stage needs a baked structure
  std::optional<DisplaceInfo> displacement;  // set when a reachable stage displaces vertices
  std::vector<std::string> included_files;  // relative to shaders/, for hot reload
  std::vector<int> nodes;                   // nodes that emitted code, in walk order
  unsigned needs = 0;
  bool writes_depth = false;
};

struct CodegenResult {
  std::optional<GeneratedShader> shader;
  Diagnostics diagnostics;
};

struct CodegenOptions {
  // Trace mode (relief trace, the stability tests): walk from this parallax node instead of the output;
  // a fullscreen pass whose pixel (i, j) enters at uv ((i + 0.5) / N, (j + 0.5) / N) + u_trace_uv_offset with
  // the view vector u_trace_view (tangent space, the plane's frame), fetching level 0, and writing
  // (hit u, hit v, hit d, height fetches) to o_color.
  int trace_node = -1;
  // Trace mode with given rays (relief trace --scene): pixel (x, y) reads its own ray from the RGBA32F texture
  // u_trace_rays, 3 texels per ray at (3x + k, y): k = 0 the entry uv (.xy), k = 1 the tangent-space view vector
  // (.xyz), k = 2 the entry uv's screen derivatives (dFdx in .xy, dFdy in .zw), which its fetches use as the render's
  // do. Its texture unit is the one past the material's samplers: GeneratedShader::samplers.size().
  bool trace_given_rays = false;
  // Include mode (the displacement-only export, docs/EXPORT.md): walk from this parallax node and write, instead of
  // a shader, a fragment-shader include (no #version, no main) defining `ReliefDisplacement relief_displace(uv,
  // view_ts, light_ts, uv_dx, uv_dy)` with the node's uniforms and samplers. GeneratedShader::vertex stays empty.
  // The node's depth_offset and silhouette_clip options are the host's: the result carries the offset instead.
  int include_node = -1;
  // Whether validation checks that texture files exist (off when textures come from memory).
  bool check_textures = true;
  // Distance volumes in 8 bits (BakeInfo::packed): what Relief's GL renderer uploads. Off, they are R32F, as the
  // export package ships them.
  bool pack_distance = false;
};

// Validates first (structural errors stop generation), then walks the reachable nodes in post-order.
CodegenResult generate(const Graph& g, Target target, const std::string& file, const CodegenOptions& options = {});

// SPIR-V bindings, unique across the two sets: the scene block (set 0), the material block (set 1), then the
// samplers (set 1, from kFirstSamplerBinding). Under GL_ARB_gl_spirv sampler binding N is texture unit N.
inline constexpr int kSceneBlockBinding = 0, kMaterialBlockBinding = 1, kFirstSamplerBinding = 2;

// Vertex attribute locations, fixed for every material so meshes bind the same way everywhere.
inline constexpr int kAttribPosition = 0, kAttribNormal = 1, kAttribUV = 2, kAttribTangent = 3;

}  // namespace relief
