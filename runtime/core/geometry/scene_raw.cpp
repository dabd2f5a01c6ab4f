#include "core/geometry/scene_raw.hpp"

#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/util/atomic_file.hpp"

namespace relief {

namespace {

const char kMagic[] = "RELIEFSCENE 1\n";

struct Writer {
  std::string out;
  template <class T>
  void pod(const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void floats(const float* f, size_t n) { out.append(reinterpret_cast<const char*>(f), n * sizeof(float)); }
  void str(const std::string& s) {
    pod(uint32_t(s.size()));
    out += s;
  }
};

struct Reader {
  const std::string& in;
  size_t at = 0;
  bool ok = true;
  bool take(void* dst, size_t n) {
    if (!ok || n > in.size() - at) return ok = false;
    std::memcpy(dst, in.data() + at, n);
    at += n;
    return true;
  }
  template <class T>
  T pod() {
    T v{};
    take(&v, sizeof v);
    return v;
  }
  // A count of items of `each` bytes that the rest of the file can hold.
  uint32_t count(size_t each) {
    uint32_t n = pod<uint32_t>();
    if (ok && each > 0 && n > (in.size() - at) / each) ok = false;
    return ok ? n : 0;
  }
  std::string str() {
    uint32_t n = count(1);
    std::string s(n, '\0');
    if (n) take(s.data(), n);
    return s;
  }
};

}  // namespace

bool save_raw_scene(const std::filesystem::path& path, const Scene& scene, std::string* error) {
  Writer w;
  w.out = kMagic;
  w.pod(uint32_t(scene.meshes.size()));
  for (const auto& m : scene.meshes) {
    w.str(m.name);
    w.pod(uint32_t(m.mesh.vertices.size()));
    w.pod(uint32_t(m.mesh.indices.size()));
    for (const Vertex& v : m.mesh.vertices) {
      const float f[12] = {v.position.x, v.position.y, v.position.z, v.normal.x, v.normal.y,  v.normal.z,
                           v.uv.x,       v.uv.y,       v.tangent.x,  v.tangent.y, v.tangent.z, v.tangent.w};
      w.floats(f, 12);
    }
    for (uint32_t i : m.mesh.indices) w.pod(i);
  }
  w.pod(uint32_t(scene.draws.size()));
  for (const auto& d : scene.draws) {
    w.pod(int32_t(d.mesh));
    w.str(d.node);
    w.floats(&d.model[0][0], 16);
  }
  w.pod(uint32_t(scene.cameras.size()));
  for (const auto& c : scene.cameras) {
    w.str(c.name);
    w.floats(&c.world[0][0], 16);
    w.pod(c.yfov);
    w.pod(uint8_t(c.aspect.has_value()));
    w.pod(c.aspect.value_or(0.0f));
    w.pod(c.znear);
    w.pod(uint8_t(c.zfar.has_value()));
    w.pod(c.zfar.value_or(0.0f));
  }
  return write_file_atomic(path, w.out, error);
}

bool load_raw_scene(const std::filesystem::path& path, Scene* out, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    if (error) *error = path.string() + ": cannot be read";
    return false;
  }
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (data.compare(0, sizeof kMagic - 1, kMagic) != 0) {
    if (error) *error = path.string() + ": not a raw scene (relief scene S.gltf --write-raw F.rscene makes one)";
    return false;
  }
  Reader r{data, sizeof kMagic - 1};
  Scene s;
  s.file = path.string();
  uint32_t meshes = r.count(12);
  for (uint32_t k = 0; k < meshes && r.ok; ++k) {
    SceneMesh m;
    m.name = r.str();
    uint32_t nv = r.count(12 * sizeof(float)), ni = r.pod<uint32_t>();
    m.mesh.vertices.resize(nv);
    for (auto& v : m.mesh.vertices) {
      float x[12];
      r.take(x, sizeof x);
      v.position = {x[0], x[1], x[2]};
      v.normal = {x[3], x[4], x[5]};
      v.uv = {x[6], x[7]};
      v.tangent = {x[8], x[9], x[10], x[11]};
    }
    if (r.ok && ni > (data.size() - r.at) / sizeof(uint32_t)) r.ok = false;
    if (!r.ok) break;
    m.mesh.indices.resize(ni);
    if (ni) r.take(m.mesh.indices.data(), size_t(ni) * sizeof(uint32_t));
    for (uint32_t i : m.mesh.indices)
      if (i >= nv) r.ok = false;
    for (const Vertex& v : m.mesh.vertices)
      for (float x : {v.position.x, v.position.y, v.position.z, v.normal.x, v.normal.y, v.normal.z, v.uv.x, v.uv.y, v.tangent.x,
                      v.tangent.y, v.tangent.z, v.tangent.w})
        if (!std::isfinite(x)) r.ok = false;
    s.meshes.push_back(std::move(m));
  }
  uint32_t draws = r.count(4 + 4 + 64);
  for (uint32_t k = 0; k < draws && r.ok; ++k) {
    SceneDraw d;
    d.mesh = r.pod<int32_t>();
    d.node = r.str();
    r.take(&d.model[0][0], 16 * sizeof(float));
    if (d.mesh < 0 || d.mesh >= int(s.meshes.size())) r.ok = false;
    for (int k = 0; k < 16; ++k)
      if (!std::isfinite(d.model[k / 4][k % 4])) r.ok = false;
    s.draws.push_back(d);
  }
  uint32_t cams = r.count(4 + 64 + 18);
  for (uint32_t k = 0; k < cams && r.ok; ++k) {
    SceneCamera c;
    c.name = r.str();
    r.take(&c.world[0][0], 16 * sizeof(float));
    c.yfov = r.pod<float>();
    bool has_aspect = r.pod<uint8_t>() != 0;
    float aspect = r.pod<float>();
    if (has_aspect) c.aspect = aspect;
    c.znear = r.pod<float>();
    bool has_far = r.pod<uint8_t>() != 0;
    float zfar = r.pod<float>();
    if (has_far) c.zfar = zfar;
    // As the glTF loader accepts a camera: a field of view in (0, pi), near above 0, far beyond near, aspect above 0.
    bool lens = c.yfov > 0.0f && c.yfov < 3.14159f && std::isfinite(c.znear) && c.znear > 0.0f &&
                (!has_far || (std::isfinite(zfar) && zfar > c.znear)) && (!has_aspect || (std::isfinite(aspect) && aspect > 0.0f));
    for (int k = 0; k < 16; ++k) lens &= std::isfinite(c.world[k / 4][k % 4]);
    if (!lens) r.ok = false;
    s.cameras.push_back(c);
  }
  if (!r.ok || r.at != data.size()) {
    if (error) *error = path.string() + ": a damaged raw scene (it ends early, or holds more or other than it says)";
    return false;
  }
  static std::atomic<uint64_t> serial{1u << 30};  // apart from the glTF loader's ids
  s.id = ++serial;
  *out = std::move(s);
  return true;
}

}  // namespace relief
