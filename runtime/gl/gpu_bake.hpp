// The bakers of runtime/bake/bake.hpp as GL compute shaders: the max pyramid, the distance volume, the cone map
// and the relaxed cone map, made on the GL device from the height texture the renderer samples (level 0, mapped
// through the height node on the device: no CPU pass over the heights, no second upload) and written straight
// into the texture a material samples (the layout and format of upload_data_texture, except that the relaxed cone map is
// RGBA32F: RGB32F is no image format). Needs GL 4.3 compute shaders on the current context.
//
// Same results as the CPU bakers: the pyramid and the distance volume bit for bit (maxima, integer distances);
// the cone ratios to the rounding of the device's sqrt and division (GLSL leaves them a few ulp loose), which
// tests/test_gpu_bake.cpp bounds.
#pragma once
#include <string>

#include "core/codegen/codegen.hpp"
#include "core/util/image.hpp"
#include "core/truth/reference.hpp"
#include "gl/gl.hpp"

namespace relief::gl {

// Whether the current context runs the compute bakers (GL 4.3 or later).
bool gpu_bakes_available();

// Whether a renderer should bake on the GPU: $RELIEF_BAKE=gpu (when available) or cpu decides; otherwise on
// devices with compute shaders that are not software rasterizers (on llvmpipe the CPU bakers are faster).
bool default_gpu_bakes();

struct GpuBakeResult {
  Texture texture;     // ready to sample (texelFetch)
  int width = 0, height = 0, depth = 1, channels = 1;  // of the structure (a packed volume: S + 1 layers)
  bool packed = false;  // a distance volume in its 8-bit form (BakeInfo::packed)
  double milliseconds = 0;          // the CPU side below, the dispatches and glFinish
  double prepare_milliseconds = 0;  // of which the CPU side before the dispatches: the image's upload where no texture was given
  double submit_milliseconds = 0;   // of which: until every command was handed to the driver (the rest: waiting)
  double gpu_milliseconds = -1;     // the device's time for the dispatches (timer query; -1: none)
  double compile_milliseconds = 0;  // compiling the bake's compute shaders (before the above)
};

// Bakes `info` (maxpyramid, distance3d with info.slices, conemap, relaxedcone) for `h` on the current context.
// `height_texture` is h.image as upload_texture made it (gl/renderer.hpp: the image in its own precision, so that
// level 0 holds what the material samples); h gives the mapping, the wrap and the size. Without one (0), the
// image is uploaded so first.
bool gpu_bake(const BakeInfo& info, const HeightSampler& h, GLuint height_texture, GpuBakeResult* out, std::string* error);
bool gpu_bake(const BakeInfo& info, const HeightSampler& h, GpuBakeResult* out, std::string* error);

// The texture read back as the CPU baker's Image (layers stacked in the rows; the relaxed map's three channels).
Image read_back(const GpuBakeResult& r);

}  // namespace relief::gl
