// A material's error on the user's scene, in screen pixels (docs/SCENES.md, "Error in pixels"): every covered pixel's
// own ray (its entry uv, its tangent-space view vector, its uv derivatives) traced by the stage's generated code and
// by the exact ground truth, the hit's uv error taken to the screen through the inverse of the pixel's uv Jacobian.
// Core and GL only, like the rest of relief_bench.
#pragma once
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "bench/scene_stats.hpp"
#include "core/util/image.hpp"

namespace relief::gl {
class Tracer;
}

namespace relief::bench {

struct SceneTrace {
  int width = 0, height = 0;
  long covered = 0;
  // Covered pixels seen from behind their shading normal (V_ts.z <= 0: the silhouette of a smooth mesh, where the
  // interpolated normal turns away from the eye). A height field is seen from above only: they are not measured.
  long behind = 0;
  long flat = 0;  // covered pixels whose uv does not move across them (|det J| = 0): not measured either
  // Over the other covered pixels. The errors in pixels: |J^-1 (uv - uv_exact)|, J = [dFdx(uv) dFdy(uv)] the pixel's own.
  // A ray missed its first surface (hidden surface, no hit) or stopped early when it is off by more than a texel and
  // more than a pixel (MetricsTally::add's seen_misses): a texel's miss inside a minified pixel is not seen.
  Metrics metrics;
  long hidden = 0, no_hit = 0, early = 0, non_finite = 0;  // pixel counts of the metrics' fractions
  // Per pixel, row 0 at the bottom: what the tally found (0 where no triangle covers the pixel), and the errors
  // (NaN where uncovered, +inf where the traced hit is not finite).
  std::vector<MetricsTally::Kind> kind;
  std::vector<float> error_px, error_texels;
  Image hits;                  // w x h x 4: the stage's u, v, d, fetches
  std::vector<float> fetches;  // per pixel, when a caller keeps them instead of `hits` (the scene fit)
  std::vector<ExactHit> exact; // per pixel (the default where uncovered)
  long worst = -1;             // the covered pixel with the largest error in pixels (-1: none)
};

// Whether pixel i is traced and measured: covered, seen from above its shading normal (V.z > 0), and with a uv that
// moves across it (a finite, non-zero uv Jacobian: a mesh with one uv everywhere has no error in pixels).
bool traced(const ScenePixels& px, size_t i);

// The rays of the covered pixels as Tracer::run_rays takes them: (3 w) x h x 4.
Image ray_image(const ScenePixels& px);

// `tracer` holds s's stage, set with given rays (Tracer::set_stage(..., given_rays = true)); px the scene's pixels in
// the stage's uv (scene_pixels with s's uv transform). `exact`: the ground truth per pixel when the caller has it (an
// earlier SceneTrace::exact for the same pixels and surface), else traced here.
bool trace_scene(gl::Tracer& tracer, const MaterialStage& s, const HeightSampler& h, const ScenePixels& px, SceneTrace* out,
                 std::string* error, const std::vector<ExactHit>* exact = nullptr);

// The error image: w x h x 3, row 0 at the bottom. Covered pixels on heat_color's scale of the error in pixels; rays on
// a hidden surface magenta, with no hit cyan, non-finite white; pixels seen from behind mid grey, uncovered dark grey.
Image error_image(const SceneTrace& t);

// A dispatch's branch per covered pixel, by the generated test's rule (the first branch whose footprint and view
// angle conditions hold): branch_color(b) per branch in `img` (w x h x 3, row 0 at the bottom, uncovered dark grey)
// and each branch's share of the covered pixels (no branches: a black image).
void branch_map(const std::vector<Branch>& branches, const ScenePixels& px, Image* img, std::vector<double>* shares);
glm::vec3 branch_color(size_t branch);  // the colour-blind-safe palette's colour of a branch (8, then repeated)

}  // namespace relief::bench
