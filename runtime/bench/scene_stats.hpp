// A scene's pixels as its camera sees them (docs/SCENES.md, "The scene's pixels"): for every covered pixel, the
// tangent-space view angle and the height map's texel footprint (texels per pixel, from the uv derivatives), with
// their histograms. Core and GL only: it runs wherever relief_bench does.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry/scene.hpp"

namespace relief::bench {

// A covered pixel's ray as the generated fragment shader sees it: the stage's entry uv, the tangent-space view
// vector and the uv's screen derivatives (what its fetches' textureGrad gets).
struct PixelRay {
  glm::vec2 uv{0.0f};
  glm::vec3 view{0.0f, 0.0f, 1.0f};
  glm::vec2 dx{0.0f}, dy{0.0f};  // dFdx(uv), dFdy(uv): the uv per pixel along the screen's x and y
};

struct ScenePixels {
  int width = 0, height = 0;
  // Per pixel, row 0 at the bottom (GL's order); NaN where no triangle covers the pixel.
  std::vector<float> angle_deg;  // acos(V_ts.z) of the frame the generated fragment shader builds, in degrees
  std::vector<float> footprint;  // texels per pixel: sqrt(|det J|) of the texel coordinates' screen Jacobian J
  std::vector<float> stretch;    // J's larger singular value: the footprint's long axis, in texels
  std::vector<PixelRay> rays;    // per pixel (meaningful where covered)
  std::vector<unsigned char> covered_mask;  // 1 where a triangle covers the pixel
  long covered = 0;
};

// How the mesh's uv becomes the stage's uv: a texcoord node's tiling and offset (uv * scale + offset).
struct UvTransform {
  glm::vec2 scale{1.0f}, offset{0.0f};
};

// Rasterises the scene through `camera` at w x h (one sample per pixel), the mesh's uv turned into the stage's by
// `uv`, `texels_per_uv` the height map's texels per unit of the stage's uv (its size times the height node's tiling).
// The frame is built by the generated shader's own code (shaders/common/frame.glsl): the interpolated normal and
// tangent, T made orthogonal to N, B = w * cross(N, T), V toward the eye.
bool scene_pixels(const Scene& scene, const SceneCamera& camera, int w, int h, glm::vec2 texels_per_uv, ScenePixels* out,
                  std::string* error, const UvTransform& uv = {});

struct Histogram {
  std::vector<double> edges;  // bins [edges[i], edges[i + 1])
  std::vector<long> counts;
  std::vector<double> fractions;  // of the covered pixels
};

struct SceneStats {
  std::string camera;
  int width = 0, height = 0;
  long covered = 0;
  double coverage = 0;  // covered / all pixels
  Histogram angle;      // 5-degree bins over [0, 90]
  Histogram footprint;  // octaves of texels per pixel: [1/64, 1/32), ..., [32, 64), and the rest in the end bins
  double angle_p50 = 0, angle_p95 = 0, footprint_p50 = 0, footprint_p95 = 0;
  double minified = 0;          // fraction of covered pixels with more than one texel per pixel
  double grazing_magnified = 0; // fraction at 70 degrees or more with at most one texel per pixel
};
SceneStats summarize(const ScenePixels& px, const std::string& camera);
// The two histograms of each camera as one PNG (gnuplot: relief scene-stats -o DIR).
bool plot_scene_stats(const std::filesystem::path& png, const std::vector<SceneStats>& all, std::string* error);

}  // namespace relief::bench
