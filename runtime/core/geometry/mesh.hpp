// Meshes with position, normal, UV and tangent frame (tangent xyz + handedness sign in w), docs/CONVENTIONS.md
// conventions: T = ds/du, B = ds/dv, B = w * (N x T). Pure math: no GL.
#pragma once
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace relief {

struct Vertex {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};
  glm::vec2 uv{0.0f};
  glm::vec4 tangent{1.0f, 0.0f, 0.0f, 1.0f};
};

struct Mesh {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;  // triangles
};

enum class MeshKind { Plane, Sphere, Cube, Torus };
std::optional<MeshKind> mesh_kind_from_string(std::string_view s);
std::string_view to_string(MeshKind k);

// A unit-sized mesh centred on the origin; the plane lies in z = 0 facing +z with u along +x, v along +y.
Mesh make_mesh(MeshKind kind, int detail = 64);
Mesh make_plane(int subdivisions = 1, float size = 2.0f);
Mesh make_sphere(int segments = 64, int rings = 32, float radius = 1.0f);
Mesh make_cube(float size = 1.6f, int subdivisions = 1);
// The mesh with about `cells` cells along each side of its parameter domain (vertex displacement).
Mesh make_dense_mesh(MeshKind kind, int cells);
Mesh make_torus(int segments = 96, int sides = 48, float major = 0.9f, float minor = 0.4f);

// Recomputes every vertex tangent from the triangles' UV derivatives. Triangles with zero UV area add
// nothing; a vertex left without a usable tangent (or with T parallel to N) gets an arbitrary tangent
// orthogonal to N. The result is always finite, unit length and orthogonal to the (unit) normal.
void compute_tangents(Mesh& m);

// sqrt(world area / uv area): world units per uv unit (u_world_per_uv, the vertex stage's depth scale); 1 when the
// mesh has no area in either.
float world_per_uv(const Mesh& m);

// Any unit vector orthogonal to unit n (a frame around N for degenerate cases).
glm::vec3 any_orthogonal(const glm::vec3& n);

}  // namespace relief
