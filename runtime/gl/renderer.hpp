// Draws a material on a mesh into an offscreen framebuffer: the preview path shared by `relief render`,
// the tests, the benchmarks and (later) the editor. Images arrive through a loader callback, so this
// layer needs no image library.
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/codegen/codegen.hpp"
#include "core/truth/reference.hpp"
#include "core/codegen/glsl_check.hpp"
#include "core/util/image.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/scene.hpp"
#include "core/model/reference_scene.hpp"
#include "gl/gl.hpp"

namespace relief::gl {

using ImageLoader = std::function<std::optional<Image>(const std::filesystem::path&, std::string* error)>;

// Orbit camera around the origin. The eye sits in direction (sin t cos p, sin t sin p, cos t) for view
// angle t from +z (the plane's normal) and azimuth p from +x toward +y: for the plane, exactly the
// tangent-space view vector V (docs/CONVENTIONS.md).
struct Camera {
  // The reference scene's (core/model/reference_scene.hpp), which the export writes into its manifests.
  float view_angle_deg = ReferenceScene::kViewAngle;
  float azimuth_deg = ReferenceScene::kAzimuth;  // looking along +v, so textures read upright
  float distance = ReferenceScene::kDistance;
  float fov_deg = ReferenceScene::kFov;
  glm::vec3 target{0.0f};  // the point orbited (the editor pans it)
  glm::vec3 eye() const;
  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;
};

struct RenderOptions {
  int width = ReferenceScene::kWidth, height = ReferenceScene::kHeight;
  MeshKind mesh = MeshKind::Plane;
  const Mesh* custom_mesh = nullptr;  // drawn instead of `mesh` when set (tests of degenerate frames)
  // Drawn instead of either when set: every mesh of the scene with its model matrix (uploaded once per Scene::id).
  // The camera is still `camera` unless view_proj and eye are set (scene_camera_options does that).
  const Scene* scene = nullptr;
  std::optional<glm::mat4> view_proj;  // replaces the camera's (the benchmark's screen-filling plane)
  std::optional<glm::vec3> eye;        // replaces the camera's position
  Camera camera;
  glm::vec3 light_dir = ReferenceScene::light_dir();  // toward the light, world space
  int samples = ReferenceScene::kSamples;          // MSAA
  glm::vec3 background = ReferenceScene::background_color();  // composited by composite_over(); the render itself clears to 0
  float uv_scale = 1.0f;   // the mesh's uvs times this (the preview's tiling)
  bool wireframe = false;  // the mesh's triangles drawn over the material
  bool clear = true;       // clear colour and depth first (off: draw into a region the caller cleared)
};

// view_proj and eye from one of the scene's cameras, for an image of opt's size.
void use_scene_camera(RenderOptions& opt, const SceneCamera& camera);

class GpuMesh {
 public:
  static GpuMesh upload(const Mesh& m);
  void draw() const;
  float world_per_uv() const { return world_per_uv_; }

 private:
  float world_per_uv_ = 1.0f;  // sqrt(world area / uv area): depth in uv units to world units
  VertexArray vao_;
  Buffer vbo_, ibo_;
  GLsizei count_ = 0;
};

// A float texture with mipmaps; 1-channel images read as grey (swizzle r -> rgb).
Texture upload_texture(const Image& img, const std::string& wrap);
// A float texture of data read with texelFetch: one level, nearest, clamped (baked structures); a 3D
// texture of `depth` layers (stacked in the image's rows) when depth > 1.
Texture upload_data_texture(const Image& img, int depth = 1);
// A distance volume (bake_distance_volume's image) in its 8-bit form: RGBA8, W x H x packed_distance_layers.
Texture upload_packed_distance(const Image& volume, int slices);

// A material ready to draw: generated code, the linked program, uniform locations, texture bindings.
struct BuiltMaterial {
  GeneratedShader shader;
  Program program;
  std::map<std::string, GLint> locations;
  std::vector<std::pair<int, GLuint>> bindings;  // texture unit, texture
  void set_param(int node, const std::string& param, const Value& v);
  void bind_textures() const;
};
using TextureCache = std::map<std::string, Texture>;  // key: resolved path + "|" + wrap

// What a build found, for a user interface to list: validation diagnostics, glslang's (with the node and
// the shaders/ file they map to) and the driver's log. Filled whether the build succeeds or not.
struct BuildReport {
  Diagnostics graph;
  std::vector<ShaderDiagnostic> shader;
  std::optional<GeneratedShader> generated;  // the code as generated, also when it failed to compile
  std::string driver_log;
  std::vector<std::string> gpu_bakes;  // the bakes upload_material ran on the GPU: "conemap 3.1 ms"
  int error_node = -1;  // the node a texture, bake or device error belongs to (-1: the whole material)
};

// A build in two steps. prepare_material is the CPU half (no GL, safe on any thread): codegen, glslang, and the
// images and baked structures the material samples, read or baked only when `uploaded` says the GL side lacks
// them. upload_material is the GL half: compile, link, upload what the GL cache lacks, set the uniforms.

// What prepare keeps between builds: decoded images (by path, while the file's size and time stay the same) and
// baked structures (by their height data and every parameter the bake reads). A structural edit that leaves the
// height map alone reads and bakes nothing.
struct PrepareCache {
  struct ImageEntry {
    uintmax_t size = 0;
    long long mtime = 0;
    std::shared_ptr<const Image> image;
  };
  std::map<std::string, ImageEntry> images;                      // key: resolved path
  std::map<std::string, std::shared_ptr<const Image>> bakes;     // key: bake_key()
  std::map<std::string, int> bake_depths;
  int image_reads = 0, bakes_run = 0;                            // what prepare did (tests, logs)
  // Leave the bakes to the GL side: upload_material runs them as compute shaders (gl/gpu_bake.hpp) straight
  // into the texture, falling back to the CPU bakers if the device refuses. Nothing is then pending here.
  // Unset: build_material decides at its first build from the context (gl::default_gpu_bakes); prepare_material
  // alone treats it as false.
  std::optional<bool> gpu_bakes;
  void forget(const std::filesystem::path& path);                // a hot-reloaded file
  // The bakes a build of `s` would run now (not in memory yet): "conemap (node 6)", ...
  std::vector<std::string> pending_bakes(const Graph& g, const GeneratedShader& s) const;
};
// Every input of a bake: its kind, form (BakeInfo::packed) and slices, the height map's identity (path, size, time) and the height node's
// parameters and wrap. Equal keys bake the same structure.
std::string bake_key(const Graph& g, const BakeInfo& bi, const std::filesystem::path& resolved);

struct PreparedMaterial {
  GeneratedShader shader;
  struct Sampler {
    int binding = 0;
    std::string key;                     // the GL cache's key: path|wrap, or bake|...
    std::string wrap;
    bool data = false;                   // a baked structure (texelFetch, one level)
    int depth = 1;                       // layers of a 3D one
    std::shared_ptr<const Image> image;  // null when the GL cache holds `key` already
    BakeInfo bake;                       // a baked structure's (`packed`: the distance volume's 8-bit form)
    // A bake left to the GL side (PrepareCache::gpu_bakes): from which height map.
    bool gpu_bake = false;
    std::shared_ptr<const Image> source;  // the height map `height` reads
    std::string source_key;               // its texture's key in the GL cache: the bake reads it there
    HeightSampler height;
  };
  std::vector<Sampler> samplers;
};

bool prepare_material(const Graph& g, const std::string& file, const CodegenOptions& options, const ImageLoader& loader,
                      PrepareCache& cache, const std::function<bool(const std::string& key)>& uploaded,
                      PreparedMaterial* out, std::string* error, BuildReport* report = nullptr);
// Textures no longer used are dropped from `cache`. On failure *error names the file and nothing changes.
bool upload_material(PreparedMaterial prepared, const std::string& file, TextureCache& cache, BuiltMaterial* out,
                     std::string* error, BuildReport* report = nullptr);

// Both steps: generates GLSL 4.50 (with `options`), checks it with glslang, compiles and links it and loads its
// textures through the caches. On failure *error names the file and node and nothing changes.
bool build_material(const Graph& g, const std::string& file, const CodegenOptions& options, const ImageLoader& loader,
                    PrepareCache& prep, TextureCache& cache, BuiltMaterial* out, std::string* error,
                    BuildReport* report = nullptr);

class Renderer {
 public:
  explicit Renderer(ImageLoader loader);
  ~Renderer();
  // Generates GLSL 4.50, checks it with glslang, compiles and links it, loads its textures. On failure
  // the previous material stays and *error says why (with the node, for shader errors).
  bool set_material(const Graph& g, const std::string& file, std::string* error, const CodegenOptions& options = {},
                    BuildReport* report = nullptr);
  // Drops cached textures read from `path` (a hot-reloaded image); the next set_material loads it again.
  void forget_texture(const std::filesystem::path& path);
  // What the CPU half of the builds read and baked so far.
  const PrepareCache& prepare_cache() const;
  // Draws one frame into the framebuffer bound now (viewport 0, 0, width, height; a scissor set by the caller
  // stays in force: compare mode draws two materials into the two halves).
  bool draw_into(const RenderOptions& opt, std::string* error);
  // Updates one live parameter's uniform, without regenerating code.
  void set_param(int node, const std::string& param, const Value& v);
  // Renders into an RGBA float image, premultiplied, alpha 0 where the mesh does not cover.
  bool render(const RenderOptions& opt, Image* out, std::string* error);
  const GeneratedShader* shader() const;
  // Draws `frames` frames after `warmup` into one offscreen target and returns the median GPU time per
  // frame in ms: timer queries on real GPUs, glFinish and a steady clock on software renderers (whose timer
  // queries are not trustworthy).
  bool time_frames(const RenderOptions& opt, int warmup, int frames, bool software, double* median_ms, std::string* error);

 private:
  bool draw(const RenderOptions& opt, const GpuMesh* custom, std::string* error);
  void draw_wire(const GpuMesh& mesh, const glm::mat4& vp);
  struct State;
  std::unique_ptr<State> s_;
};

// Runs one parallax stage of a material in trace mode (see CodegenOptions::trace_node): for an N x N grid of
// entry points and one tangent-space view vector, or for given rays (a scene's pixels), the hit uv, depth
// fraction d and the height fetches. The options that need a mesh and a camera (depth offset, silhouette clip,
// self-shadowing) are switched off for the trace.
class Tracer {
 public:
  explicit Tracer(ImageLoader loader);
  // given_rays: the stage traces run_rays' rays (CodegenOptions::trace_given_rays) instead of run's grid.
  bool set_stage(const Graph& g, int node, const std::string& file, std::string* error, bool check_textures = true,
                 bool given_rays = false);
  void set_param(int node, const std::string& param, const Value& v) { built_.set_param(node, param, v); }
  // out: N x N x 4 floats (u, v, d, fetches).
  bool run(int n, const glm::vec3& view, Image* out, std::string* error, glm::vec2 uv_offset = glm::vec2(0.0f));
  // The footprint run's rays stand for (uv per pixel along the screen's x and y; math.glsl's RELIEF_FOOTPRINT_DX):
  // what a dispatch's footprint condition and a stage's tolerance in pixels read. The fetches keep level 0. Default 0:
  // no footprint (no footprint branch taken, tolerances off).
  void set_footprint(glm::vec2 dx, glm::vec2 dy) { footprint_ = glm::vec4(dx, dy); }
  // rays: (3 w) x h x 4 floats, ray (x, y) in texels 3x + 0 (entry uv), 3x + 1 (tangent-space view vector) and 3x + 2
  // (the entry uv's dFdx in .xy, dFdy in .zw); out: w x h x 4 floats (u, v, d, fetches).
  bool run_rays(const Image& rays, Image* out, std::string* error);
  const GeneratedShader& shader() const { return built_.shader; }

 private:
  ImageLoader loader_;
  PrepareCache prep_;
  TextureCache cache_;
  BuiltMaterial built_;
  bool ready_ = false, given_rays_ = false;
  glm::vec4 footprint_{0.0f};
  // Draws the fullscreen triangle into a w x h RGBA32F target with the program's uniforms set, and reads it back.
  bool draw_pass(int w, int h, Image* out, std::string* error);
};

// The render is premultiplied over a transparent black clear (alpha 0 where the mesh does not cover);
// this puts it over an opaque background.
void composite_over(Image& rgba, const glm::vec3& background);

}  // namespace relief::gl
