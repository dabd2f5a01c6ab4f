// Tangents as glTF 2.0 requires them of a mesh that has none: the MikkTSpace rules (the de facto standard that
// baking tools write normal maps against), written here from the algorithm's description. Pure math: no GL.
#pragma once
#include "core/geometry/mesh.hpp"

namespace relief {

struct TangentReport {
  long corners = 0;              // triangle corners (3 per triangle)
  long degenerate_triangles = 0; // zero uv area or zero position area: they take a neighbour's frame
  long vertices_in = 0, vertices_out = 0;  // after welding equal vertices, and after splitting (below)
  long mirrored_corners = 0;     // corners whose frame is mirrored (w = -1)
};

// Recomputes every vertex tangent by MikkTSpace's rules:
// - vertices equal in position, normal and uv are one vertex (welded);
// - each triangle's tangent is its dP/du direction, made unit; w = +1 where its uv winding is counter-clockwise
//   (the uv map is orientation-preserving), -1 where it is mirrored;
// - at each vertex, the triangles around it form groups: those of one uv orientation joined through shared edges.
//   A group's tangent is the sum of its triangles' tangents, each projected into the plane of the vertex normal,
//   made unit and weighted by the triangle's angle at the vertex (angle measured in that plane); then made unit;
// - a vertex with several groups (a mirror seam, a fan split by a degenerate triangle) becomes one vertex per
//   group (the indices are rewritten); a triangle with no uv area takes the first group of each of its vertices,
//   and a vertex that only triangles of no area use (no pixel shows it) gets the reference implementation's default:
//   +x made orthogonal to its normal, w = -1.
// Normals are made unit (a zero or non-finite normal becomes +z). The result is finite everywhere.
// Relief's uv has v up (docs/CONVENTIONS.md section 6), so these are exactly glTF's tangents once a glTF uv is read as
// (u, 1 - v): T along +u, B = w * cross(N, T) along +v of the image seen upright.
TangentReport generate_tangents(Mesh& m);

}  // namespace relief
