// Normal maps between the two reference frames (docs/FRAMES.md): tangent space (relative to the per-vertex frame
// T = dP/du, B = w * cross(N, T), N) and object space (the mesh's model space). Pure math: no GL, no image files.
#pragma once
#include <string>

#include "core/util/image.hpp"
#include "core/geometry/mesh.hpp"

namespace relief {

enum class NormalSpace { Tangent, Object };

struct NormalConversion {
  long texels = 0;        // texels of the output
  long covered = 0;       // texels some triangle of the mesh covers (in its uv layout, wrapped into [0, 1)^2)
  long conflicted = 0;    // texels several places of the mesh cover with frames that disagree (> 1 degree):
                          // repeated, mirrored or overlapping uvs, which one object-space texel cannot serve
  long filled = 0;        // uncovered texels filled from their neighbours (so filtering at seams reads sense)
};

// Converts `in` (RGB = n * 0.5 + 0.5, OpenGL green for tangent space) from one frame to the other over the mesh's
// uv layout: every texel centre inside a triangle gets the frame the fragment shader builds there (interpolated N
// and T, T made orthogonal to N, B = w * cross(N, T), as relief_tangent_frame does, with u_model the identity).
// Where several triangles cover a texel the last one wins and the texel counts as conflicted when their frames
// disagree. `out` has the size of `in`, three channels.
NormalConversion convert_normal_map(const Image& in, const Mesh& mesh, NormalSpace to, Image* out);

// The object-space vector displacement map (the vertex_vector stage) equivalent to moving the mesh along its
// normals by (1 - h) * amplitude, h the height map's first channel at each texel: RGB = -N * (1 - h) * amplitude,
// in model units, N the interpolated vertex normal there. Same rasterisation and conflict count as above.
NormalConversion vector_displacement_from_height(const Image& height, const Mesh& mesh, float amplitude, Image* out);

}  // namespace relief
