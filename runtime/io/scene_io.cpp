#include "io/scene_io.hpp"

#include <atomic>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <tuple>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

// tinygltf from its Debian package, built here without its image decoders: a scene's geometry and cameras are all
// Relief reads (materials bring their own images), so no image in a scene file is ever decoded.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "core/geometry/tangents.hpp"

namespace relief {

namespace {

bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// glTF's +y up to Relief's +z up: (x, y, z) -> (x, -z, y).
glm::mat4 y_up_to_z_up() { return glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(1, 0, 0)); }

struct Loader {
  const tinygltf::Model& model;
  const SceneLimits& limits;
  std::string file;
  std::string* error;

  bool fail(const std::string& where, const std::string& what) {
    if (error) *error = file + ": " + where + ": " + what;
    return false;
  }

  // An accessor's elements as floats, `comps` per element: float components, or (where `normalized_ok`) normalized
  // unsigned bytes and shorts. Every offset is checked against its buffer view and buffer.
  bool read(int index, int type, int comps, bool normalized_ok, const std::string& where, const char* what,
            std::vector<float>* out) {
    if (index < 0 || index >= static_cast<int>(model.accessors.size()))
      return fail(where, std::string(what) + " names accessor " + std::to_string(index) + ", which does not exist");
    const tinygltf::Accessor& a = model.accessors[index];
    std::string acc = std::string(what) + " (accessor " + std::to_string(index) + ")";
    if (a.sparse.isSparse) return fail(where, acc + " is sparse, which Relief does not read");
    if (a.type != type) return fail(where, acc + " has type " + std::to_string(a.type) + ", expected VEC" + std::to_string(comps));
    int csize = 0;
    bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    if (is_float) csize = 4;
    else if (normalized_ok && a.normalized && a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) csize = 1;
    else if (normalized_ok && a.normalized && a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) csize = 2;
    else return fail(where, acc + " has component type " + std::to_string(a.componentType) +
                                (normalized_ok ? ", expected float or normalized unsigned byte or short" : ", expected float"));
    if (a.count > static_cast<size_t>(limits.max_vertices))
      return fail(where, acc + " has " + std::to_string(a.count) + " elements, over the limit of " +
                             std::to_string(limits.max_vertices));
    out->assign(a.count * comps, 0.0f);
    if (a.bufferView < 0) return true;  // no buffer view: all zeros, as glTF says
    const unsigned char* base = nullptr;
    size_t stride = 0;
    if (!span(a, csize * comps, acc, where, &base, &stride)) return false;
    for (size_t e = 0; e < a.count; ++e) {
      const unsigned char* p = base + e * stride;
      for (int c = 0; c < comps; ++c) {
        float f = 0;
        if (csize == 4) std::memcpy(&f, p + 4 * c, 4);
        else if (csize == 1) f = p[c] / 255.0f;
        else {
          uint16_t s;
          std::memcpy(&s, p + 2 * c, 2);
          f = s / 65535.0f;
        }
        (*out)[e * comps + c] = f;
      }
    }
    return true;
  }

  bool read_indices(int index, const std::string& where, std::vector<uint32_t>* out) {
    if (index < 0 || index >= static_cast<int>(model.accessors.size()))
      return fail(where, "indices name accessor " + std::to_string(index) + ", which does not exist");
    const tinygltf::Accessor& a = model.accessors[index];
    std::string acc = "indices (accessor " + std::to_string(index) + ")";
    if (a.sparse.isSparse) return fail(where, acc + " are sparse, which Relief does not read");
    if (a.type != TINYGLTF_TYPE_SCALAR) return fail(where, acc + " are not scalars");
    int csize = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                            : 0;
    if (!csize) return fail(where, acc + " have component type " + std::to_string(a.componentType) + ", expected an unsigned integer");
    if (a.count > static_cast<size_t>(limits.max_triangles) * 3)
      return fail(where, acc + " count " + std::to_string(a.count) + " is over the limit of " +
                             std::to_string(limits.max_triangles) + " triangles");
    out->assign(a.count, 0);
    if (a.bufferView < 0) return true;
    const unsigned char* base = nullptr;
    size_t stride = 0;
    if (!span(a, csize, acc, where, &base, &stride)) return false;
    for (size_t e = 0; e < a.count; ++e) {
      const unsigned char* p = base + e * stride;
      uint32_t v = 0;
      if (csize == 1) v = p[0];
      else if (csize == 2) {
        uint16_t s;
        std::memcpy(&s, p, 2);
        v = s;
      } else std::memcpy(&v, p, 4);
      (*out)[e] = v;
    }
    return true;
  }

  bool span(const tinygltf::Accessor& a, size_t elem, const std::string& acc, const std::string& where,
            const unsigned char** base, size_t* stride) {
    if (a.bufferView >= static_cast<int>(model.bufferViews.size()))
      return fail(where, acc + " names buffer view " + std::to_string(a.bufferView) + ", which does not exist");
    const tinygltf::BufferView& v = model.bufferViews[a.bufferView];
    if (v.buffer < 0 || v.buffer >= static_cast<int>(model.buffers.size()))
      return fail(where, acc + ": buffer view " + std::to_string(a.bufferView) + " names buffer " + std::to_string(v.buffer) +
                             ", which does not exist");
    const tinygltf::Buffer& b = model.buffers[v.buffer];
    *stride = v.byteStride ? v.byteStride : elem;
    if (*stride < elem) return fail(where, acc + ": byte stride " + std::to_string(*stride) + " is below the element size");
    // By subtraction, so that no offset from the file (any 64-bit value) can wrap a sum: the view within its buffer,
    // then the accessor's elements within the view. count * stride fits 64 bits for any count under the limits.
    if (v.byteOffset > b.data.size() || v.byteLength > b.data.size() - v.byteOffset)
      return fail(where, "buffer view " + std::to_string(a.bufferView) + " runs past the end of buffer " +
                             std::to_string(v.buffer) + " (" + std::to_string(b.data.size()) + " bytes" +
                             (b.data.empty() ? ": missing or empty" : "") + ")");
    unsigned long long span = a.count ? (a.count - 1) * (unsigned long long)*stride + elem : 0;
    if (a.byteOffset > v.byteLength || span > v.byteLength - a.byteOffset)
      return fail(where, acc + " at offset " + std::to_string(a.byteOffset) + " needs " + std::to_string(span) +
                             " bytes of buffer view " + std::to_string(a.bufferView) + ", which has " + std::to_string(v.byteLength));
    *base = b.data.data() + v.byteOffset + a.byteOffset;
    return true;
  }

  // One primitive as a triangle mesh.
  bool primitive(int mesh_index, int prim_index, long budget, SceneMesh* out) {
    const tinygltf::Mesh& gm = model.meshes[mesh_index];
    const tinygltf::Primitive& p = gm.primitives[prim_index];
    std::string where = "mesh \"" + gm.name + "\" (" + std::to_string(mesh_index) + "), primitive " + std::to_string(prim_index);
    out->name = where;
    int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      const char* names[] = {"points", "lines", "line loop", "line strip"};
      return fail(where, std::string("is made of ") + (mode >= 0 && mode < 4 ? names[mode] : "an unknown mode") +
                             " (mode " + std::to_string(mode) + "): Relief draws triangles only");
    }
    auto attr = [&](const char* name) {
      auto it = p.attributes.find(name);
      return it == p.attributes.end() ? -1 : it->second;
    };
    int ipos = attr("POSITION"), inrm = attr("NORMAL"), iuv = attr("TEXCOORD_0"), itan = attr("TANGENT");
    if (ipos < 0) return fail(where, "has no POSITION attribute");
    if (iuv < 0) return fail(where, "has no TEXCOORD_0: a displacement material needs uvs");
    std::vector<float> pos, nrm, uv, tan;
    if (!read(ipos, TINYGLTF_TYPE_VEC3, 3, false, where, "POSITION", &pos)) return false;
    size_t n = pos.size() / 3;
    if (!read(iuv, TINYGLTF_TYPE_VEC2, 2, true, where, "TEXCOORD_0", &uv)) return false;
    if (inrm >= 0 && !read(inrm, TINYGLTF_TYPE_VEC3, 3, false, where, "NORMAL", &nrm)) return false;
    // Without normals glTF says to ignore the tangents too: they belong to normals the flat ones replace.
    if (itan >= 0 && inrm >= 0 && !read(itan, TINYGLTF_TYPE_VEC4, 4, false, where, "TANGENT", &tan)) return false;
    auto same_count = [&](const std::vector<float>& v, int comps, const char* what) {
      return v.empty() || v.size() / comps == n ? true : fail(where, std::string(what) + " has " + std::to_string(v.size() / comps) +
                                                                      " elements, POSITION " + std::to_string(n));
    };
    if (!same_count(uv, 2, "TEXCOORD_0") || !same_count(nrm, 3, "NORMAL") || !same_count(tan, 4, "TANGENT")) return false;
    std::vector<uint32_t> idx;
    if (p.indices >= 0) {
      if (!read_indices(p.indices, where, &idx)) return false;
    } else {
      idx.resize(n);
      for (size_t i = 0; i < n; ++i) idx[i] = static_cast<uint32_t>(i);
    }
    for (size_t i = 0; i < idx.size(); ++i)
      if (idx[i] >= n)
        return fail(where, "index " + std::to_string(i) + " is " + std::to_string(idx[i]) + ", past the " + std::to_string(n) + " vertices");
    // The triangles this primitive makes, against what is left of the scene's budget, before any is built; and the
    // vertices flat normals would make of them.
    long triangles = mode == TINYGLTF_MODE_TRIANGLES ? long(idx.size() / 3) : std::max(0L, long(idx.size()) - 2);
    if (triangles > budget)
      return fail(where, "has " + std::to_string(triangles) + " triangles: the scene would have more than " +
                             std::to_string(limits.max_triangles));
    if (inrm < 0 && 3 * triangles > limits.max_vertices)
      return fail(where, "has no normals: its " + std::to_string(triangles) + " flat-shaded triangles would need " +
                             std::to_string(3 * triangles) + " vertices, over the limit of " + std::to_string(limits.max_vertices));
    std::vector<uint32_t> tri;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (idx.size() % 3) return fail(where, std::to_string(idx.size()) + " indices are not a whole number of triangles");
      tri = std::move(idx);
    } else {
      for (size_t i = 2; i < idx.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN) tri.insert(tri.end(), {idx[0], idx[i - 1], idx[i]});
        else if (i % 2 == 0) tri.insert(tri.end(), {idx[i - 2], idx[i - 1], idx[i]});
        else tri.insert(tri.end(), {idx[i - 1], idx[i - 2], idx[i]});  // odd strip triangles keep the winding
      }
    }
    if (tri.empty()) return fail(where, "has no triangles");
    Mesh m;
    m.vertices.resize(n);
    for (size_t i = 0; i < n; ++i) {
      Vertex& v = m.vertices[i];
      v.position = {pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]};
      if (!finite(v.position)) return fail(where, "POSITION " + std::to_string(i) + " is not finite");
      v.uv = {uv[2 * i], 1.0f - uv[2 * i + 1]};  // glTF's v runs down the image, Relief's up
      if (!std::isfinite(v.uv.x) || !std::isfinite(v.uv.y)) return fail(where, "TEXCOORD_0 " + std::to_string(i) + " is not finite");
      if (!nrm.empty()) {
        v.normal = {nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]};
        if (!finite(v.normal)) return fail(where, "NORMAL " + std::to_string(i) + " is not finite");
      }
      if (!tan.empty()) {
        glm::vec3 t(tan[4 * i], tan[4 * i + 1], tan[4 * i + 2]);
        float w = tan[4 * i + 3];
        if (!finite(t) || !std::isfinite(w)) return fail(where, "TANGENT " + std::to_string(i) + " is not finite");
        float len = glm::length(t);
        v.tangent = glm::vec4(len > 1e-20f ? t / len : any_orthogonal(glm::normalize(v.normal)), w < 0.0f ? -1.0f : 1.0f);
      }
    }
    m.indices = std::move(tri);
    if (nrm.empty()) {
      // Flat normals, as glTF requires: every triangle its own three vertices.
      Mesh flat;
      flat.vertices.reserve(m.indices.size());
      for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        Vertex a = m.vertices[m.indices[t]], b = m.vertices[m.indices[t + 1]], c = m.vertices[m.indices[t + 2]];
        glm::vec3 fn = glm::cross(b.position - a.position, c.position - a.position);
        float len = glm::length(fn);
        fn = len > 0.0f && std::isfinite(len) ? fn / len : glm::vec3(0, 0, 1);
        for (Vertex* v : {&a, &b, &c}) {
          v->normal = fn;
          flat.indices.push_back(static_cast<uint32_t>(flat.vertices.size()));
          flat.vertices.push_back(*v);
        }
      }
      m = std::move(flat);
    }
    if (tan.empty()) {
      generate_tangents(m);
      out->generated_tangents = true;
    } else {
      for (auto& v : m.vertices) {  // normals unit, tangents orthogonal to them (the file's w kept)
        float len = glm::length(v.normal);
        v.normal = len > 1e-20f ? v.normal / len : glm::vec3(0, 0, 1);
        glm::vec3 t = glm::vec3(v.tangent) - v.normal * glm::dot(v.normal, glm::vec3(v.tangent));
        float tl = glm::length(t);
        v.tangent = glm::vec4(tl > 1e-6f ? t / tl : any_orthogonal(v.normal), v.tangent.w);
      }
    }
    out->mesh = std::move(m);
    return true;
  }

  static glm::mat4 local(const tinygltf::Node& nd) {
    if (nd.matrix.size() == 16) {
      glm::mat4 m;
      for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = static_cast<float>(nd.matrix[i]);  // column-major, as GL
      return m;
    }
    glm::mat4 m(1.0f);
    if (nd.translation.size() == 3)
      m = glm::translate(m, glm::vec3(float(nd.translation[0]), float(nd.translation[1]), float(nd.translation[2])));
    if (nd.rotation.size() == 4) {
      glm::quat q(float(nd.rotation[3]), float(nd.rotation[0]), float(nd.rotation[1]), float(nd.rotation[2]));  // w, x, y, z
      m = m * glm::mat4_cast(glm::normalize(q));
    }
    if (nd.scale.size() == 3) m = glm::scale(m, glm::vec3(float(nd.scale[0]), float(nd.scale[1]), float(nd.scale[2])));
    return m;
  }

  bool nodes(const std::vector<int>& roots, Scene* s) {
    std::map<std::tuple<int, int, bool>, int> loaded;  // (mesh, primitive, mirrored) -> Scene::meshes index
    std::set<int> on_path, visited;
    std::function<bool(int, const glm::mat4&, int)> walk = [&](int ni, const glm::mat4& parent, int depth) -> bool {
      std::string where = "node " + std::to_string(ni);
      if (ni < 0 || ni >= static_cast<int>(model.nodes.size())) return fail(where, "does not exist");
      const tinygltf::Node& nd = model.nodes[ni];
      if (!nd.name.empty()) where += " \"" + nd.name + "\"";
      if (on_path.count(ni)) return fail(where, "is its own ancestor (the node hierarchy has a cycle)");
      // glTF gives a node one parent: a node reached twice would be walked again with each of its subtrees.
      if (visited.count(ni)) return fail(where, "is reached twice (a child of two nodes, or of a scene twice): glTF nodes have one parent");
      if (depth > 1024) return fail(where, "is more than 1024 nodes deep");
      visited.insert(ni);
      glm::mat4 world = parent * local(nd);
      for (int i = 0; i < 16; ++i)
        if (!std::isfinite(glm::value_ptr(world)[i])) return fail(where, "has a transform that is not finite");
      if (nd.mesh >= 0) {
        if (nd.mesh >= static_cast<int>(model.meshes.size())) return fail(where, "names mesh " + std::to_string(nd.mesh) + ", which does not exist");
        const tinygltf::Mesh& gm = model.meshes[nd.mesh];
        // A mirroring transform turns cross(N, T) over: such a draw gets its own copy of the mesh with w negated, so
        // that B = w cross(N, T) stays the image of the bitangent (the renderer flips the winding for it).
        bool mirrored = mirrors(world);
        for (int pi = 0; pi < static_cast<int>(gm.primitives.size()); ++pi) {
          auto key = std::make_tuple(nd.mesh, pi, mirrored);
          auto it = loaded.find(key);
          if (it == loaded.end()) {
            SceneMesh sm;
            auto plain = loaded.find(std::make_tuple(nd.mesh, pi, !mirrored));
            if (plain != loaded.end()) {
              sm = s->meshes[plain->second];
            } else if (!primitive(nd.mesh, pi, limits.max_triangles - s->triangles(), &sm)) {
              return false;
            }
            if (mirrored) {
              sm.name += " (mirrored by its node)";
              for (auto& v : sm.mesh.vertices) v.tangent.w = -v.tangent.w;
            } else if (plain != loaded.end()) {
              sm.name = sm.name.substr(0, sm.name.rfind(" (mirrored by its node)"));
              for (auto& v : sm.mesh.vertices) v.tangent.w = -v.tangent.w;
            }
            it = loaded.emplace(key, static_cast<int>(s->meshes.size())).first;
            s->meshes.push_back(std::move(sm));
          }
          if (static_cast<int>(s->draws.size()) >= limits.max_draws)
            return fail(where, "the scene places more than " + std::to_string(limits.max_draws) + " meshes");
          s->draws.push_back({it->second, nd.name.empty() ? "node " + std::to_string(ni) : nd.name, world});
          if (s->triangles() > limits.max_triangles)
            return fail(where, "the scene has more than " + std::to_string(limits.max_triangles) + " triangles");
        }
      }
      if (nd.camera >= 0) {
        if (nd.camera >= static_cast<int>(model.cameras.size()))
          return fail(where, "names camera " + std::to_string(nd.camera) + ", which does not exist");
        const tinygltf::Camera& gc = model.cameras[nd.camera];
        if (gc.type == "perspective") {
          SceneCamera c;
          c.name = !gc.name.empty() ? gc.name : !nd.name.empty() ? nd.name : "camera " + std::to_string(nd.camera);
          glm::mat4 w = world;
          for (int k = 0; k < 3; ++k) {  // rigid: scale removed
            glm::vec3 col(w[k]);
            float len = glm::length(col);
            if (!(len > 1e-20f)) return fail(where, "places camera \"" + c.name + "\" with a degenerate transform");
            w[k] = glm::vec4(col / len, 0.0f);
          }
          c.world = w;
          const auto& pp = gc.perspective;
          if (!(pp.yfov > 0.0 && pp.yfov < 3.14159) || !(pp.znear > 0.0))
            return fail("camera \"" + c.name + "\"", "needs yfov in (0, pi) and znear > 0");
          c.yfov = static_cast<float>(pp.yfov);
          c.znear = static_cast<float>(pp.znear);
          if (pp.aspectRatio > 0.0) c.aspect = static_cast<float>(pp.aspectRatio);
          if (pp.zfar > pp.znear) c.zfar = static_cast<float>(pp.zfar);
          s->cameras.push_back(c);
        } else {
          s->warnings.push_back("camera " + std::to_string(nd.camera) + " (" + gc.type + ") skipped: only perspective cameras are read");
        }
      }
      on_path.insert(ni);
      for (int child : nd.children)
        if (!walk(child, world, depth + 1)) return false;
      on_path.erase(ni);
      return true;
    };
    for (int r : roots)
      if (!walk(r, y_up_to_z_up(), 0)) return false;
    return true;
  }
};

}  // namespace

bool load_scene(const std::filesystem::path& path, Scene* out, std::string* error, const SceneLimits& limits) {
  std::string file = path.string();
  std::ifstream probe(path, std::ios::binary);
  if (!probe) {
    if (error) *error = file + ": cannot open the scene file";
    return false;
  }
  char magic[4] = {0, 0, 0, 0};
  probe.read(magic, 4);
  bool glb = probe.gcount() == 4 && std::memcmp(magic, "glTF", 4) == 0;
  probe.close();
  tinygltf::Model model;
  tinygltf::TinyGLTF gltf;
  gltf.SetImageLoader(skip_image, nullptr);
  std::string err, warn;
  bool ok = false;
  try {
    ok = glb ? gltf.LoadBinaryFromFile(&model, &err, &warn, file) : gltf.LoadASCIIFromFile(&model, &err, &warn, file);
  } catch (const std::exception& e) {
    err = e.what();
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    for (auto& c : err)
      if (c == '\n') c = ';';
    if (err.size() > 300) err = err.substr(0, 300) + "...";  // tinygltf quotes whole data: URIs
    if (error) *error = file + ": not a readable glTF 2.0 file: " + (err.empty() ? "tinygltf failed" : err);
    return false;
  }
  static std::atomic<uint64_t> serial{0};
  Scene s;
  s.file = file;
  s.id = ++serial;
  Loader l{model, limits, file, error};
  // A required extension changes what the data means (compressed or quantised geometry): refused unless it only
  // concerns what Relief does not read (materials, textures, lights).
  for (const auto& ext : model.extensionsRequired) {
    bool harmless = ext.rfind("KHR_materials_", 0) == 0 || ext == "KHR_texture_transform" || ext == "KHR_texture_basisu" ||
                    ext == "EXT_texture_webp" || ext == "KHR_lights_punctual";
    if (!harmless) return l.fail("extensionsRequired", "\"" + ext + "\" is not supported by Relief (geometry it would decode)");
  }
  // The files the scene reads besides itself (external buffers): a change to them is a change to the scene.
  for (const auto& b : model.buffers)
    if (!b.uri.empty() && b.uri.rfind("data:", 0) != 0) s.files.push_back((path.parent_path() / b.uri).lexically_normal().string());
  std::vector<int> roots;
  int si = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (si < static_cast<int>(model.scenes.size())) roots = model.scenes[si].nodes;
  else if (!model.scenes.empty()) return l.fail("scene " + std::to_string(si), "does not exist");
  else {  // no scene: every root node
    std::vector<bool> child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (!child[i]) roots.push_back(static_cast<int>(i));
  }
  if (!l.nodes(roots, &s)) return false;
  if (s.draws.empty()) return l.fail("scene", "places no mesh");
  *out = std::move(s);
  return true;
}

}  // namespace relief
