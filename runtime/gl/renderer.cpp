#include "gl/renderer.hpp"

#include <algorithm>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <tuple>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "bake/bake.hpp"
#include "gl/gpu_bake.hpp"
#include "core/codegen/glsl_check.hpp"
#include "core/model/conventions.hpp"

namespace relief::gl {

glm::vec3 Camera::eye() const {
  return ReferenceScene::orbit_eye(view_angle_deg, azimuth_deg, distance, target);
}

glm::mat4 Camera::view() const {
  glm::vec3 e = eye();
  glm::vec3 dir = glm::normalize(target - e);
  // +z up, except looking (almost) straight down the z axis, where "up" is the direction away from the
  // eye's azimuth, so the image turns smoothly as the view angle goes to 0.
  glm::vec3 up(0, 0, 1);
  if (std::fabs(glm::dot(dir, up)) > 0.999f) {
    float p = glm::radians(azimuth_deg);
    up = -glm::vec3(std::cos(p), std::sin(p), 0.0f);
  }
  return glm::lookAt(e, target, up);
}

glm::mat4 Camera::projection(float aspect) const {
  return ReferenceScene::perspective(fov_deg, aspect);
}

void use_scene_camera(RenderOptions& opt, const SceneCamera& camera) {
  float aspect = float(std::max(1, opt.width)) / float(std::max(1, opt.height));
  opt.view_proj = camera.projection(aspect) * camera.view();
  opt.eye = camera.eye();
}

GpuMesh GpuMesh::upload(const Mesh& m) {
  GpuMesh g;
  g.world_per_uv_ = relief::world_per_uv(m);
  g.vao_ = make_vertex_array();
  g.vbo_ = make_buffer();
  g.ibo_ = make_buffer();
  glNamedBufferStorage(g.vbo_.id(), m.vertices.size() * sizeof(Vertex), m.vertices.data(), 0);
  glNamedBufferStorage(g.ibo_.id(), m.indices.size() * sizeof(uint32_t), m.indices.data(), 0);
  GLuint vao = g.vao_.id();
  glVertexArrayVertexBuffer(vao, 0, g.vbo_.id(), 0, sizeof(Vertex));
  glVertexArrayElementBuffer(vao, g.ibo_.id());
  auto attr = [&](GLuint loc, GLint n, size_t offset) {
    glEnableVertexArrayAttrib(vao, loc);
    glVertexArrayAttribFormat(vao, loc, n, GL_FLOAT, GL_FALSE, static_cast<GLuint>(offset));
    glVertexArrayAttribBinding(vao, loc, 0);
  };
  attr(kAttribPosition, 3, offsetof(Vertex, position));
  attr(kAttribNormal, 3, offsetof(Vertex, normal));
  attr(kAttribUV, 2, offsetof(Vertex, uv));
  attr(kAttribTangent, 4, offsetof(Vertex, tangent));
  g.count_ = static_cast<GLsizei>(m.indices.size());
  return g;
}

void GpuMesh::draw() const {
  glBindVertexArray(vao_.id());
  glDrawElements(GL_TRIANGLES, count_, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

namespace {
// Textures of 1-4 channels: internal format by precision and channel count, and pixel format by channel count.
constexpr GLenum kFloatInternal[] = {GL_R32F, GL_RG32F, GL_RGB32F, GL_RGBA32F};
constexpr GLenum kUnorm8Internal[] = {GL_R8, GL_RG8, GL_RGB8, GL_RGBA8};
constexpr GLenum kUnorm16Internal[] = {GL_R16, GL_RG16, GL_RGB16, GL_RGBA16};
constexpr GLenum kFloatFormat[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
}  // namespace

// In the image's own precision (Image::bits: what the export's manifest states as gl_internal_format), so that the
// mips glGenerateTextureMipmap makes are a host's: an 8-bit image's mips are rounded to 8 bits. The float pixels
// go up as GL_FLOAT; GL rounds them to the nearest UNORM value, which for values read from an 8- or 16-bit file
// is the file's own.
Texture upload_texture(const Image& img, const std::string& wrap) {
  const GLenum* kInternal = img.bits == 8 ? kUnorm8Internal : img.bits == 16 ? kUnorm16Internal : kFloatInternal;
  const GLenum* kFormat = kFloatFormat;
  int c = std::clamp(img.channels, 1, 4);
  Texture t = make_texture(GL_TEXTURE_2D);
  int levels = 1;
  for (int s = std::max(img.width, img.height); s > 1; s >>= 1) ++levels;
  glTextureStorage2D(t.id(), levels, kInternal[c - 1], img.width, img.height);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(t.id(), 0, 0, 0, img.width, img.height, kFormat[c - 1], GL_FLOAT, img.pixels.data());
  glGenerateTextureMipmap(t.id());
  GLenum w = wrap == "clamp" ? GL_CLAMP_TO_EDGE : wrap == "mirror" ? GL_MIRRORED_REPEAT : GL_REPEAT;
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, w);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, w);
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  if (c == 1) {
    const GLint swizzle[] = {GL_RED, GL_RED, GL_RED, GL_ONE};
    glTextureParameteriv(t.id(), GL_TEXTURE_SWIZZLE_RGBA, swizzle);
  }
  return t;
}

namespace {
void set_uniform(GLuint prog, GLint loc, const Value& v) {
  if (loc < 0) return;
  switch (v.kind) {
    case ParamKind::Float: glProgramUniform1f(prog, loc, float(v.num[0])); break;
    case ParamKind::Int: case ParamKind::Bool: glProgramUniform1i(prog, loc, int(std::lround(v.num[0]))); break;
    case ParamKind::Vec2: glProgramUniform2f(prog, loc, float(v.num[0]), float(v.num[1])); break;
    case ParamKind::Vec3: glProgramUniform3f(prog, loc, float(v.num[0]), float(v.num[1]), float(v.num[2])); break;
    case ParamKind::Vec4:
      glProgramUniform4f(prog, loc, float(v.num[0]), float(v.num[1]), float(v.num[2]), float(v.num[3]));
      break;
    default: break;
  }
}
}  // namespace

void BuiltMaterial::set_param(int node, const std::string& param, const Value& v) {
  for (auto& u : shader.uniforms)
    if (!u.scene && u.node == node && u.param == param) {
      u.value = v;
      set_uniform(program.id(), locations[u.name], v);
    }
}

void BuiltMaterial::bind_textures() const {
  for (const auto& [unit, tex] : bindings) glBindTextureUnit(unit, tex);
}

namespace {

// A file's size and modification time: what says its data has not changed (0, 0 for a loader's in-memory names).
std::pair<uintmax_t, long long> file_signature(const std::filesystem::path& p) {
  std::error_code ec;
  uintmax_t size = std::filesystem::file_size(p, ec);
  if (ec) return {0, 0};
  auto t = std::filesystem::last_write_time(p, ec);
  return {size, ec ? 0 : (long long)t.time_since_epoch().count()};
}

// A texture's key in the GL cache: with the file's size and time, so that a changed file is a new texture even if
// nobody called forget().
std::string texture_key(const std::filesystem::path& resolved, const std::string& wrap) {
  auto [size, mtime] = file_signature(resolved);
  return resolved.string() + "|" + wrap + "|" + std::to_string(size) + "|" + std::to_string(mtime);
}

}  // namespace

std::string bake_key(const Graph& g, const BakeInfo& bi, const std::filesystem::path& resolved) {
  auto [size, mtime] = file_signature(resolved);
  std::string key = "bake|" + bi.kind + (bi.packed ? "8" : "") + "|" + std::to_string(bi.slices) + "|" + bi.wrap + "|" + resolved.string() + "|" +
                    std::to_string(size) + "|" + std::to_string(mtime);
  if (const Node* h = g.find(bi.height_node))
    for (const auto& [name, v] : h->params) {
      if (name == "tiling" || name == "offset") continue;  // the trace applies them; the bake reads texels
      key += "|" + name + "=" + v.str;
      for (double x : v.num) key += "," + glsl_float(x);
    }
  return key;
}

std::vector<std::string> PrepareCache::pending_bakes(const Graph& g, const GeneratedShader& s) const {
  std::vector<std::string> out;
  if (gpu_bakes.value_or(false)) return out;  // milliseconds on the GL side: nothing to announce
  for (const auto& smp : s.samplers) {
    if (smp.bake < 0 || bakes.count(bake_key(g, s.bakes[smp.bake], smp.resolved))) continue;
    const BakeInfo& b = s.bakes[smp.bake];
    // Two volumes of one node differ by their slices (a dispatch's sphere branches): say which.
    std::string what = b.kind + (b.type().volume ? " " + std::to_string(b.slices) + " slices" : "") + " (node " +
                       std::to_string(b.stage) + ")";
    if (std::find(out.begin(), out.end(), what) == out.end()) out.push_back(what);
  }
  return out;
}

void PrepareCache::forget(const std::filesystem::path& path) {
  std::string p = path.lexically_normal().string();
  images.erase(p);
  std::erase_if(bakes, [&](const auto& kv) { return kv.first.find("|" + p + "|") != std::string::npos; });
}

namespace {
// Whether the device holds a 3D texture of w x h x d texels; else *error says why.
bool fits_3d(int w, int h, int d, std::string* error) {
  GLint max3d = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  if (w <= max3d && h <= max3d && d <= max3d) return true;
  if (error)
    *error = "the distance volume (" + std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(d) +
             ") is larger than this device's 3D textures (" + std::to_string(max3d) + " a side)";
  return false;
}

// Float distance volumes larger than this (bytes) are uploaded in their 8-bit form: 512 MiB, or
// RELIEF_PACK_DISTANCE_ABOVE_MB (0: always 8 bits).
double pack_distance_above() {
  const char* e = std::getenv("RELIEF_PACK_DISTANCE_ABOVE_MB");
  return (e && *e ? std::max(0.0, std::atof(e)) : 512.0) * 1024 * 1024;
}

bool fits_3d_volume(const PreparedMaterial::Sampler& ps, std::string* error) {
  const int S = BakeKind::clamp_slices(ps.bake.slices);
  const Image* img = ps.gpu_bake ? ps.source.get() : ps.image.get();
  if (!img) return true;
  const int w = img->width, h = ps.gpu_bake ? img->height : img->height / (S + 1);
  return fits_3d(w, h, ps.bake.packed ? packed_distance_layers(S) : S + 1, error);
}
}  // namespace

bool prepare_material(const Graph& g, const std::string& file, const CodegenOptions& options, const ImageLoader& loader,
                      PrepareCache& cache, const std::function<bool(const std::string& key)>& uploaded,
                      PreparedMaterial* out, std::string* error, BuildReport* report) {
  // An image, from the cache while its file is unchanged.
  auto image = [&](const std::filesystem::path& resolved, int node, std::shared_ptr<const Image>* img) {
    auto sig = file_signature(resolved);
    std::string k = resolved.lexically_normal().string();
    auto it = cache.images.find(k);
    if (it != cache.images.end() && it->second.size == sig.first && it->second.mtime == sig.second) {
      *img = it->second.image;
      return true;
    }
    std::string err;
    auto loaded = loader ? loader(resolved, &err) : std::nullopt;
    if (!loaded) {
      if (error) *error = file + ": node " + std::to_string(node) + " (texture): " + err;
      if (report) report->error_node = node;
      return false;
    }
    ++cache.image_reads;
    *img = std::make_shared<const Image>(std::move(*loaded));
    cache.images[k] = {sig.first, sig.second, *img};
    return true;
  };
  // Distance volumes are sampled as floats (R32F): on the H100 the 8-bit form costs 23-28% more to trace
  // (docs/BENCHMARKS.md); a material with a volume over pack_distance_above() bytes of floats, or past the
  // device's 3D textures, gets the 8-bit form (3-4x smaller) instead.
  CodegenOptions opt = options;
  opt.pack_distance = false;
  CodegenResult gen = generate(g, Target::GLSL450, file, opt);
  if (gen.shader) {
    bool large = false;
    for (const auto& smp : gen.shader->samplers) {
      if (smp.bake < 0 || !gen.shader->bakes[smp.bake].type().volume) continue;
      const BakeInfo& bi = gen.shader->bakes[smp.bake];
      std::shared_ptr<const Image> img;
      if (!image(smp.resolved, bi.texture_node, &img)) continue;  // reported below, where it is needed
      const int layers = bi.layers();
      if (double(img->width) * img->height * layers * 4 > pack_distance_above() || !fits_3d(img->width, img->height, layers, nullptr))
        large = true;
    }
    if (large) {
      opt.pack_distance = true;
      gen = generate(g, Target::GLSL450, file, opt);
    }
  }
  if (report) {
    *report = BuildReport{};
    report->graph = gen.diagnostics;
    report->generated = gen.shader;
  }
  if (!gen.shader) {
    std::string msg;
    for (const auto& d : gen.diagnostics)
      if (d.severity == Diagnostic::Severity::Error) msg += format(d) + "\n";
    if (error) *error = msg.empty() ? "code generation failed" : msg;
    return false;
  }
  ShaderCheck check = check_shader(*gen.shader);
  if (report) report->shader = check.diagnostics;
  if (!check.ok) {
    std::string msg;
    for (const auto& d : check.diagnostics)
      if (d.severity == "error") msg += file + ": " + format_with_context(d, *gen.shader);
    if (error) *error = msg;
    return false;
  }
  PreparedMaterial p;
  for (const auto& smp : gen.shader->samplers) {
    PreparedMaterial::Sampler ps;
    ps.binding = smp.binding;
    ps.wrap = smp.wrap;
    if (smp.bake >= 0) {
      // A baked structure: from the height map through the bake (and its disk cache), unless an equal one is
      // uploaded or baked already.
      const BakeInfo& bi = gen.shader->bakes[smp.bake];
      ps.data = true;
      ps.bake = bi;
      ps.key = bake_key(g, bi, smp.resolved);
      if (auto d = cache.bake_depths.find(ps.key); d != cache.bake_depths.end()) ps.depth = d->second;
      if (!(uploaded && uploaded(ps.key) && cache.bake_depths.count(ps.key))) {
        auto it = cache.bakes.find(ps.key);
        if (it != cache.bakes.end()) {
          ps.image = it->second;
        } else if (cache.gpu_bakes.value_or(false)) {
          if (!image(smp.resolved, bi.texture_node, &ps.source)) return false;
          ps.gpu_bake = true;
          ps.source_key = texture_key(smp.resolved, bi.wrap);
          ps.height = HeightSampler::from_graph(g, bi.height_node, ps.source.get());
          ps.depth = bi.layers();
          cache.bake_depths[ps.key] = ps.depth;
        } else {
          std::shared_ptr<const Image> img;
          if (!image(smp.resolved, bi.texture_node, &img)) return false;
          HeightSampler hs = HeightSampler::from_graph(g, bi.height_node, img.get());
          BakeResult br;
          std::string err;
          if (!relief::bake(bi, hs, &br, &err)) {
            if (error) *error = file + ": node " + std::to_string(bi.stage) + ": bake failed: " + err;
            if (report) report->error_node = bi.stage;
            return false;
          }
          ++cache.bakes_run;
          ps.image = std::make_shared<const Image>(std::move(br.image));
          cache.bakes[ps.key] = ps.image;
          cache.bake_depths[ps.key] = br.depth;
        }
        ps.depth = cache.bake_depths[ps.key];
      }
    } else {
      ps.key = texture_key(smp.resolved, smp.wrap);
      if (!(uploaded && uploaded(ps.key)) && !image(smp.resolved, smp.node, &ps.image)) return false;
    }
    p.samplers.push_back(std::move(ps));
  }
  p.shader = std::move(*gen.shader);
  *out = std::move(p);
  return true;
}

bool upload_material(PreparedMaterial prepared, const std::string& file, TextureCache& cache, BuiltMaterial* out,
                     std::string* error, BuildReport* report) {
  const GeneratedShader& shader = prepared.shader;
  std::string log;
  auto vs = compile_shader(GL_VERTEX_SHADER, shader.vertex.text, &log);
  if (!vs) {
    if (error) *error = file + ": the driver rejected the vertex shader:\n" + log;
    if (report) report->driver_log = log;
    return false;
  }
  auto fs = compile_shader(GL_FRAGMENT_SHADER, shader.fragment.text, &log);
  if (!fs) {
    if (error) *error = file + ": the driver rejected the fragment shader:\n" + log;
    if (report) report->driver_log = log;
    return false;
  }
  auto prog = link_program(*vs, *fs, &log);
  if (!prog) {
    if (error) *error = file + ": the driver could not link the program:\n" + log;
    if (report) report->driver_log = log;
    return false;
  }
  // Textures: reuse what the cache holds, upload the rest.
  TextureCache textures;
  std::vector<std::pair<int, GLuint>> bindings;
  for (const auto& ps : prepared.samplers) {
    if (!textures.count(ps.key)) {
      auto it = cache.find(ps.key);
      if (it != cache.end()) {
        textures[ps.key] = std::move(it->second);
        cache.erase(it);
      } else if (std::string why; ps.data && ps.bake.type().volume && !fits_3d_volume(ps, &why)) {
        for (auto& [k, t] : textures) cache[k] = std::move(t);
        if (error) *error = file + ": node " + std::to_string(ps.bake.stage) + ": " + why;
        if (report) report->error_node = ps.bake.stage;
        return false;
      } else if (ps.gpu_bake) {
        // From the height map's texture: the one this material samples, or one the cache holds, or uploaded here
        // and kept for the texture sampler (if any) and the next bake of the same map.
        if (!textures.count(ps.source_key)) {
          if (auto c = cache.find(ps.source_key); c != cache.end()) {
            textures[ps.source_key] = std::move(c->second);
            cache.erase(c);
          } else {
            textures[ps.source_key] = upload_texture(*ps.source, ps.bake.wrap);
          }
        }
        GpuBakeResult r;
        std::string err;
        if (gpu_bake(ps.bake, ps.height, textures[ps.source_key].id(), &r, &err)) {
          textures[ps.key] = std::move(r.texture);
          if (report) {
            char line[128];
            std::snprintf(line, sizeof line, "%s (node %d) %.1f ms", ps.bake.kind.c_str(), ps.bake.stage, r.milliseconds);
            report->gpu_bakes.push_back(line);
          }
        } else {  // the device refused: the CPU bakers make the same structure
          std::fprintf(stderr, "%s: node %d: the GPU bake failed, baking on the CPU: %s\n", file.c_str(), ps.bake.stage, err.c_str());
          BakeResult br;
          if (!relief::bake(ps.bake, ps.height, &br, &err)) {
            for (auto& [k, t] : textures) cache[k] = std::move(t);
            if (error) *error = file + ": node " + std::to_string(ps.bake.stage) + ": bake failed: " + err;
            if (report) report->error_node = ps.bake.stage;
            return false;
          }
          textures[ps.key] = ps.bake.packed ? upload_packed_distance(br.image, ps.bake.slices) : upload_data_texture(br.image, br.depth);
        }
      } else if (ps.image) {
        textures[ps.key] = !ps.data          ? upload_texture(*ps.image, ps.wrap)
                           : ps.bake.packed ? upload_packed_distance(*ps.image, ps.bake.slices)
                                            : upload_data_texture(*ps.image, ps.depth);
      } else {  // prepare was told it was uploaded; it went meanwhile
        for (auto& [k, t] : textures) cache[k] = std::move(t);
        if (error) *error = file + ": internal: texture " + ps.key + " is neither prepared nor uploaded";
        return false;
      }
    }
    bindings.push_back({ps.binding, textures[ps.key].id()});
  }
  cache = std::move(textures);
  out->bindings = std::move(bindings);
  out->program = std::move(*prog);
  out->shader = std::move(prepared.shader);
  out->locations.clear();
  for (const auto& u : out->shader.uniforms) {
    GLint loc = glGetUniformLocation(out->program.id(), u.name.c_str());
    out->locations[u.name] = loc;
    if (!u.scene) set_uniform(out->program.id(), loc, u.value);
  }
  return true;
}

bool build_material(const Graph& g, const std::string& file, const CodegenOptions& options, const ImageLoader& loader,
                    PrepareCache& prep, TextureCache& cache, BuiltMaterial* out, std::string* error, BuildReport* report) {
  PreparedMaterial p;
  if (!prep.gpu_bakes) prep.gpu_bakes = default_gpu_bakes();
  auto uploaded = [&](const std::string& key) { return cache.count(key) > 0; };
  if (!prepare_material(g, file, options, loader, prep, uploaded, &p, error, report)) return false;
  return upload_material(std::move(p), file, cache, out, error, report);
}

Texture upload_data_texture(const Image& img, int depth) {
  const GLenum* kInternal = kFloatInternal;
  const GLenum* kFormat = kFloatFormat;
  int c = std::clamp(img.channels, 1, 4);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  Texture t;
  if (depth > 1) {  // layers stacked in the image's rows
    t = make_texture(GL_TEXTURE_3D);
    int h = img.height / depth;
    glTextureStorage3D(t.id(), 1, kInternal[c - 1], img.width, h, depth);
    glTextureSubImage3D(t.id(), 0, 0, 0, 0, img.width, h, depth, kFormat[c - 1], GL_FLOAT, img.pixels.data());
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  } else {
    t = make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(t.id(), 1, kInternal[c - 1], img.width, img.height);
    glTextureSubImage2D(t.id(), 0, 0, 0, img.width, img.height, kFormat[c - 1], GL_FLOAT, img.pixels.data());
  }
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

Texture upload_packed_distance(const Image& volume, int slices) {
  const int S = BakeKind::clamp_slices(slices), W = volume.width, H = volume.height / (S + 1);
  std::vector<uint8_t> bytes = pack_distance_volume(volume, S);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  Texture t = make_texture(GL_TEXTURE_3D);
  glTextureStorage3D(t.id(), 1, GL_RGBA8, W, H, packed_distance_layers(S));
  glTextureSubImage3D(t.id(), 0, 0, 0, 0, W, H, packed_distance_layers(S), GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
  for (GLenum p : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) glTextureParameteri(t.id(), p, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return t;
}

struct Renderer::State {
  ImageLoader loader;
  PrepareCache prep;
  TextureCache textures;
  std::optional<BuiltMaterial> material;
  std::map<std::tuple<MeshKind, float, int>, GpuMesh> meshes;  // by kind, uv scale and density (0: the usual)
  uint64_t scene_id = 0;                                 // the scene scene_meshes hold
  float scene_uv_scale = 1.0f;
  std::vector<GpuMesh> scene_meshes;
  Program wire;                                          // the wireframe overlay
  GLint wire_vp = -1;
};

Renderer::Renderer(ImageLoader loader) : s_(std::make_unique<State>()) { s_->loader = std::move(loader); }
Renderer::~Renderer() = default;

const GeneratedShader* Renderer::shader() const { return s_->material ? &s_->material->shader : nullptr; }

bool Renderer::set_material(const Graph& g, const std::string& file, std::string* error, const CodegenOptions& options,
                            BuildReport* report) {
  BuiltMaterial built;
  if (!build_material(g, file, options, s_->loader, s_->prep, s_->textures, &built, error, report)) return false;
  s_->material = std::move(built);
  return true;
}

void Renderer::forget_texture(const std::filesystem::path& path) {
  std::string p = path.lexically_normal().string();
  std::erase_if(s_->textures, [&](const auto& kv) {
    return kv.first.rfind(p + "|", 0) == 0 || kv.first.find("|" + p + "|") != std::string::npos;
  });
  s_->prep.forget(path);
}

const PrepareCache& Renderer::prepare_cache() const { return s_->prep; }

void Renderer::set_param(int node, const std::string& param, const Value& v) {
  if (s_->material) s_->material->set_param(node, param, v);
}

namespace {
struct Target {
  Framebuffer msfbo, fbo;
  Renderbuffer color, depth, resolved;
  int w = 0, h = 0;
  bool make(int width, int height, int samples, std::string* error, GLenum color_format = GL_RGBA32F) {
    w = std::max(1, width);
    h = std::max(1, height);
    msfbo = make_framebuffer();
    fbo = make_framebuffer();
    color = make_renderbuffer();
    depth = make_renderbuffer();
    resolved = make_renderbuffer();
    // One sample is no multisampling: asking for 1 lets a driver pick its smallest multisample count (Mesa: 4).
    int s = samples > 1 ? samples : 0;
    glNamedRenderbufferStorageMultisample(color.id(), s, color_format, w, h);
    glNamedRenderbufferStorageMultisample(depth.id(), s, GL_DEPTH_COMPONENT24, w, h);
    glNamedRenderbufferStorage(resolved.id(), color_format, w, h);
    glNamedFramebufferRenderbuffer(msfbo.id(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color.id());
    glNamedFramebufferRenderbuffer(msfbo.id(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.id());
    glNamedFramebufferRenderbuffer(fbo.id(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolved.id());
    if (glCheckNamedFramebufferStatus(msfbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE ||
        glCheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      if (error) *error = "the offscreen framebuffer is incomplete (" + std::to_string(w) + "x" + std::to_string(h) + ")";
      return false;
    }
    return true;
  }
};
}  // namespace

// Draws one frame of the current material into the bound framebuffer (`custom`: the uploaded custom mesh).
bool Renderer::draw(const RenderOptions& opt, const GpuMesh* custom, std::string* error) {
  if (!s_->material) {
    if (error) *error = "no material is set";
    return false;
  }
  BuiltMaterial& mat = *s_->material;
  int w = std::max(1, opt.width), h = std::max(1, opt.height);
  float uv_scale = std::isfinite(opt.uv_scale) && opt.uv_scale > 0.0f ? opt.uv_scale : 1.0f;
  // Vertex displacement draws a dense version of the mesh.
  int detail = mat.shader.displacement ? std::clamp(mat.shader.displacement->resolution, 8, 2048) : 0;
  auto key = std::make_tuple(opt.mesh, uv_scale, detail);
  auto mit = s_->meshes.find(key);
  if (!custom && !opt.scene && mit == s_->meshes.end()) {
    Mesh m = detail ? make_dense_mesh(opt.mesh, detail) : make_mesh(opt.mesh);
    for (auto& v : m.vertices) v.uv *= uv_scale;
    mit = s_->meshes.emplace(key, GpuMesh::upload(m)).first;
  }
  const GpuMesh* single = nullptr;
  if (opt.scene) {
    if (s_->scene_id != opt.scene->id || s_->scene_uv_scale != uv_scale || s_->scene_meshes.size() != opt.scene->meshes.size()) {
      s_->scene_meshes.clear();
      for (const auto& sm : opt.scene->meshes) {
        if (uv_scale == 1.0f) {
          s_->scene_meshes.push_back(GpuMesh::upload(sm.mesh));
        } else {
          Mesh m = sm.mesh;
          for (auto& v : m.vertices) v.uv *= uv_scale;
          s_->scene_meshes.push_back(GpuMesh::upload(m));
        }
      }
      s_->scene_id = opt.scene->id;
      s_->scene_uv_scale = uv_scale;
    }
  } else {
    single = custom ? custom : &mit->second;
  }

  glViewport(0, 0, w, h);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  if (opt.clear) {
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }

  GLuint prog = mat.program.id();
  glUseProgram(prog);
  glm::mat4 vp = opt.view_proj ? *opt.view_proj : opt.camera.projection(float(w) / float(h)) * opt.camera.view();
  glm::vec3 eye = opt.eye ? *opt.eye : opt.camera.eye();
  glm::vec3 light = glm::normalize(opt.light_dir);
  auto loc = [&](const char* n) {
    auto it = mat.locations.find(n);
    return it == mat.locations.end() ? -1 : it->second;
  };
  if (GLint l = loc("u_view_proj"); l >= 0) glProgramUniformMatrix4fv(prog, l, 1, GL_FALSE, glm::value_ptr(vp));
  if (GLint l = loc("u_camera_pos"); l >= 0) glProgramUniform3fv(prog, l, 1, glm::value_ptr(eye));
  if (GLint l = loc("u_light_dir"); l >= 0) glProgramUniform3fv(prog, l, 1, glm::value_ptr(light));
  mat.bind_textures();
  auto draw_mesh = [&](const GpuMesh& mesh, const glm::mat4& model) {
    glm::mat3 nmat = glm::transpose(glm::inverse(glm::mat3(model)));
    glFrontFace(mirrors(model) ? GL_CW : GL_CCW);  // a mirrored draw's winding turned back, as glTF says
    if (GLint l = loc("u_model"); l >= 0) glProgramUniformMatrix4fv(prog, l, 1, GL_FALSE, glm::value_ptr(model));
    if (GLint l = loc("u_normal_matrix"); l >= 0) glProgramUniformMatrix3fv(prog, l, 1, GL_FALSE, glm::value_ptr(nmat));
    if (GLint l = loc("u_world_per_uv"); l >= 0) glProgramUniform1f(prog, l, mesh.world_per_uv());
    mesh.draw();
  };
  if (single) {
    draw_mesh(*single, glm::mat4(1.0f));
  } else {
    for (const auto& d : opt.scene->draws)
      if (d.mesh >= 0 && d.mesh < static_cast<int>(s_->scene_meshes.size())) draw_mesh(s_->scene_meshes[d.mesh], d.model);
  }
  glFrontFace(GL_CCW);
  if (opt.wireframe) {
    if (single) draw_wire(*single, vp);
    else
      for (const auto& d : opt.scene->draws)
        if (d.mesh >= 0 && d.mesh < static_cast<int>(s_->scene_meshes.size())) {
          glFrontFace(mirrors(d.model) ? GL_CW : GL_CCW);  // culled as the draw was
          draw_wire(s_->scene_meshes[d.mesh], vp * d.model);
        }
    glFrontFace(GL_CCW);
  }
  glUseProgram(0);
  return true;
}

void Renderer::draw_wire(const GpuMesh& mesh, const glm::mat4& vp) {
  if (!s_->wire.id()) {
    const char* vs = "#version 450 core\nlayout(location = 0) in vec3 a_position;\nuniform mat4 u_vp;\n"
                     "void main() { gl_Position = u_vp * vec4(a_position, 1.0); }\n";
    const char* fs = "#version 450 core\nout vec4 o_color;\nvoid main() { o_color = vec4(0.95, 0.75, 0.2, 1.0); }\n";
    std::string log;
    auto v = compile_shader(GL_VERTEX_SHADER, vs, &log);
    auto f = compile_shader(GL_FRAGMENT_SHADER, fs, &log);
    if (!v || !f) return;
    auto p = link_program(*v, *f, &log);
    if (!p) return;
    s_->wire = std::move(*p);
    s_->wire_vp = glGetUniformLocation(s_->wire.id(), "u_vp");
  }
  glUseProgram(s_->wire.id());
  glProgramUniformMatrix4fv(s_->wire.id(), s_->wire_vp, 1, GL_FALSE, glm::value_ptr(vp));
  glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
  glEnable(GL_POLYGON_OFFSET_LINE);
  glPolygonOffset(-1.0f, -1.0f);
  glDepthFunc(GL_LEQUAL);
  mesh.draw();
  glDepthFunc(GL_LESS);
  glDisable(GL_POLYGON_OFFSET_LINE);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
}

bool Renderer::draw_into(const RenderOptions& opt, std::string* error) { return draw(opt, nullptr, error); }

bool Renderer::render(const RenderOptions& opt, Image* out, std::string* error) {
  errors();  // what other code left queued is not this render's
  Target t;
  if (!t.make(opt.width, opt.height, std::max(1, opt.samples), error)) return false;
  glBindFramebuffer(GL_FRAMEBUFFER, t.msfbo.id());
  std::optional<GpuMesh> custom;
  if (opt.custom_mesh) custom = GpuMesh::upload(*opt.custom_mesh);
  if (!draw(opt, custom ? &*custom : nullptr, error)) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return false;
  }
  glBlitNamedFramebuffer(t.msfbo.id(), t.fbo.id(), 0, 0, t.w, t.h, 0, 0, t.w, t.h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, t.fbo.id());
  Image img(t.w, t.h, 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, t.w, t.h, GL_RGBA, GL_FLOAT, img.pixels.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  std::string err = errors();
  if (!err.empty()) {
    if (error) *error = "OpenGL reported errors while rendering: " + err;
    return false;
  }
  *out = std::move(img);
  return true;
}

bool Renderer::time_frames(const RenderOptions& opt, int warmup, int frames, bool software, double* median_ms,
                           std::string* error) {
  // An 8-bit target: the frame's format is not what is measured, and float targets make the cost of
  // writing pixels (ROP-bound on compute GPUs) drown the shader's.
  Target t;
  if (!t.make(opt.width, opt.height, std::max(1, opt.samples), error, GL_RGBA8)) return false;
  glBindFramebuffer(GL_FRAMEBUFFER, t.msfbo.id());
  std::optional<GpuMesh> custom;
  if (opt.custom_mesh) custom = GpuMesh::upload(*opt.custom_mesh);
  std::vector<double> times;
  TimerQuery q;
  for (int i = 0; i < warmup + std::max(1, frames); ++i) {
    double ms = 0;
    if (software) {
      glFinish();
      auto t0 = std::chrono::steady_clock::now();
      if (!draw(opt, custom ? &*custom : nullptr, error)) return false;
      glFinish();
      ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    } else {
      q.begin();
      if (!draw(opt, custom ? &*custom : nullptr, error)) return false;
      q.end();
      ms = q.milliseconds();
    }
    if (i >= warmup) times.push_back(ms);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  std::sort(times.begin(), times.end());
  *median_ms = times[times.size() / 2];
  std::string err = errors();
  if (!err.empty()) {
    if (error) *error = "OpenGL reported errors while timing: " + err;
    return false;
  }
  return true;
}

Tracer::Tracer(ImageLoader loader) : loader_(std::move(loader)) {}

bool Tracer::set_stage(const Graph& g, int node, const std::string& file, std::string* error, bool check_textures,
                       bool given_rays) {
  Graph copy = g;
  if (Node* n = copy.find(node)) {
    n->params["depth_offset"] = Value::b(false);
    n->params["silhouette_clip"] = Value::b(false);
    n->params["self_shadow"] = Value::e("off");
  }
  CodegenOptions opt;
  opt.trace_node = node;
  opt.check_textures = check_textures;
  opt.trace_given_rays = given_rays;
  BuiltMaterial built;
  if (!build_material(copy, file, opt, loader_, prep_, cache_, &built, error)) return false;
  built_ = std::move(built);
  ready_ = true;
  given_rays_ = given_rays;
  return true;
}

bool Tracer::run(int n, const glm::vec3& view, Image* out, std::string* error, glm::vec2 uv_offset) {
  if (!ready_ || given_rays_) {
    if (error) *error = ready_ ? "the stage was set for given rays (run_rays)" : "no stage is set";
    return false;
  }
  n = std::clamp(n, 1, 8192);
  GLuint prog = built_.program.id();
  glProgramUniform2f(prog, built_.locations["u_trace_size"], float(n), float(n));
  glProgramUniform2f(prog, built_.locations["u_trace_uv_offset"], uv_offset.x, uv_offset.y);
  glProgramUniform3f(prog, built_.locations["u_trace_view"], view.x, view.y, view.z);
  glProgramUniform4f(prog, built_.locations["u_trace_footprint"], footprint_.x, footprint_.y, footprint_.z, footprint_.w);
  return draw_pass(n, n, out, error);
}

bool Tracer::run_rays(const Image& rays, Image* out, std::string* error) {
  if (!ready_ || !given_rays_) {
    if (error) *error = ready_ ? "the stage was set for a grid of entry points (run)" : "no stage is set";
    return false;
  }
  if (rays.channels != 4 || rays.width % 3 != 0 || rays.width < 3 || rays.height < 1) {
    if (error) *error = "the rays are not a (3 w) x h x 4 image";
    return false;
  }
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (rays.width > max_size || rays.height > max_size) {
    if (error) *error = "the rays (" + std::to_string(rays.width / 3) + " x " + std::to_string(rays.height) +
                        ") exceed the device's texture size (" + std::to_string(max_size) + " texels, 3 per ray)";
    return false;
  }
  Texture tex = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(tex.id(), 1, GL_RGBA32F, rays.width, rays.height);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(tex.id(), 0, 0, 0, rays.width, rays.height, GL_RGBA, GL_FLOAT, rays.pixels.data());
  glTextureParameteri(tex.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(tex.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTextureUnit(GLuint(built_.shader.samplers.size()), tex.id());  // CodegenOptions::trace_given_rays
  bool ok = draw_pass(rays.width / 3, rays.height, out, error);
  glBindTextureUnit(GLuint(built_.shader.samplers.size()), 0);
  return ok;
}

bool Tracer::draw_pass(int w, int h, Image* out, std::string* error) {
  Framebuffer fbo = make_framebuffer();
  Renderbuffer color = make_renderbuffer();
  glNamedRenderbufferStorage(color.id(), GL_RGBA32F, w, h);
  glNamedFramebufferRenderbuffer(fbo.id(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color.id());
  VertexArray vao = make_vertex_array();
  glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
  glViewport(0, 0, w, h);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUseProgram(built_.program.id());
  built_.bind_textures();
  glBindVertexArray(vao.id());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glUseProgram(0);
  Image img(w, h, 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, img.pixels.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  std::string err = errors();
  if (!err.empty()) {
    if (error) *error = "OpenGL reported errors while tracing: " + err;
    return false;
  }
  *out = std::move(img);
  return true;
}

void composite_over(Image& rgba, const glm::vec3& background) {
  for (int y = 0; y < rgba.height; ++y)
    for (int x = 0; x < rgba.width; ++x) {
      float a = std::clamp(rgba.at(x, y, 3), 0.0f, 1.0f);
      for (int c = 0; c < 3; ++c) rgba.at(x, y, c) += background[c] * (1.0f - a);
      rgba.at(x, y, 3) = 1.0f;
    }
}

}  // namespace relief::gl
