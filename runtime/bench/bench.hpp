// Measuring the speed/accuracy trade: every method's error against the exact ground truth and its cost,
// per (method, parameters, height map, view angle). Links the core and GL only (no image files), so the
// same code runs here and on the GPU machine.
#pragma once
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/model/graph.hpp"
#include "core/truth/ground_truth.hpp"
#include "core/util/image.hpp"
#include "core/geometry/mesh.hpp"
#include "core/model/types.hpp"

namespace relief::gl {
class Tracer;
struct RenderOptions;
}

namespace relief::bench {

// The floor band: a stage's hit at d >= 1 - kFloorBand is "at the floor" (d = 1, h = 0). A stage computes d in
// float: each operation rounds by at most 2^-24 relative, and a ray's d comes out of at most RELIEF_STEP_CAP (256)
// steps of a few (at most 16) roundings each, so a d meant to be 1 lies within 256 * 16 * 2^-24 = 2^-12 of it.
constexpr double kFloorBand = 1.0 / 4096.0;

// One rule for a ray that missed its first surface (docs/BENCHMARKS.md, "Missed surfaces"): its hit is more
// than a texel from the exact first intersection, beyond it along the ray (d > d_exact), and the field rises
// above the ray somewhere between the two (it went through or behind a feature). Such a ray counts once: as
// `no_hit` where its hit is in the floor band (it found nothing before the floor), else as `wrong_surface`.
struct Metrics {
  double mean = 0, p95 = 0, p99 = 0, max = 0;  // hit-uv error in texels
  double wrong_surface = 0;  // fraction of entry points that missed the first surface and hit a hidden one
  double no_hit = 0;         // fraction that missed the first surface and ran to the floor (the floor band)
  double non_finite = 0;     // fraction with a NaN or Inf in the result
  // Fraction that stopped more than a texel before the first surface: in an exact stage, a ray that passes
  // within float's resolution of a crease or a spike's corner and is taken as touching it (the stage errs to
  // the near side; docs/CONVENTIONS.md, "Watertight in float"). Counted in the errors too.
  double early = 0;
  double fetches = 0;        // mean height fetches per pixel, counted by the shader
  // The hit-uv error in screen pixels: the uv error through the inverse of the pixel's uv footprint (the
  // footprint compare() was given; without one, 0).
  double mean_px = 0, p95_px = 0, p99_px = 0, max_px = 0;
  // Every ray that missed its first surface, either way: what the fit refuses.
  double missed() const { return wrong_surface + no_hit; }
};

// The metrics of a set of traced rays, taken one ray at a time (compare() and the scene trace share it).
class MetricsTally {
 public:
  // Behind, Flat: never added; what the scene trace marks for a pixel seen from behind its shading normal, and for
  // one whose uv does not move across it.
  enum class Kind : unsigned char { Ok = 1, Early, Hidden, NoHit, NonFinite, Behind, Flat };
  struct Ray {
    Kind kind = Kind::Ok;
    double texels = 0, pixels = 0;  // the hit's error (pixels: 0 without a footprint); +inf when not finite
  };
  // One ray: its traced hit (uv, d) and fetches, its exact hit, its entry (uv0, on the surface the ground truth reads:
  // shifted for the reference plane) and view vector; `footprint` the uv per screen pixel along x and y (columns) for
  // the error in pixels, or nullptr. A miss (or an early stop) is an error of more than a texel; with `seen_misses`
  // (a scene's pixels) also of more than a pixel: a miss inside a minified pixel is not one the pixel shows.
  Ray add(glm::dvec2 uv, double d, double fetches, const ExactHit& exact, const HeightSampler& h, glm::dvec2 uv0,
          glm::dvec3 V, double depth, const glm::dmat2* footprint, bool seen_misses = false);
  Metrics finish();  // over every ray added

 private:
  std::vector<double> err_, err_px_;
  double fetches_ = 0;
  long rays_ = 0, wrong_ = 0, miss_ = 0, bad_ = 0, early_ = 0;
};

// gpu: N x N x 4 (u, v, d, fetches) from the Tracer; exact: exact_grid for the same rays (shifted by entry_shift
// for a polygon at `reference`). Errors in texels of the height texture as the field samples it (its tiling).
// footprint: the uv per screen pixel along x and y (columns) the rays stand for, for the errors in pixels. per_ray:
// each ray's error in texels (row-major, +inf where the result is not finite). seen_misses: MetricsTally::add's.
Metrics compare(const Image& gpu, const std::vector<ExactHit>& exact, const HeightSampler& h, glm::dvec3 V, double depth,
                double reference = 1.0, const glm::dmat2* footprint = nullptr, std::vector<double>* per_ray = nullptr,
                bool seen_misses = false);

// The footprint of a pixel on a plane at `density` texels per pixel (1: the bench's frame), seen along V: across the
// view, `density` texels of h per pixel; along it, density / V.z (the plane foreshortened). Columns: the uv per
// pixel along the screen's x (across) and y (along the view's direction on the plane).
glm::dmat2 plane_footprint(const HeightSampler& h, glm::dvec3 V, double density);
// Pixels per uv along each uv direction through a footprint: |J^-1 duv|, +inf where J is singular.
double pixels_of(const glm::dmat2& footprint, glm::dvec2 duv);

// The one probe: a material's displacement as every measurement sees it (the editor's compare mode, `relief
// trace`, the bench and the fit): its parallax node (a stage or a dispatch), the height node and texture behind
// it, and the surface those define (depth, reference plane).
struct MaterialStage {
  Graph graph;              // the material as probe_graph leaves it: the trace feeds the stage's uv and view
  int stage = -1, height_node = -1, texture_node = -1;
  std::string texture;      // the height texture parameter as written (graph.resolve finds the file)
  double depth = 0.05, reference = 1.0;
  // The texels of the height map per screen pixel, on a plane seen face on, that a traced ray stands for
  // (`relief trace --texel-density`): the errors in pixels are measured through that pixel's footprint.
  double texel_density = 1.0;
  // Whether a miss (or an early stop) must also be over a pixel through that footprint to count (MetricsTally::add's
  // seen_misses): a budget in pixels (relief fit --budget-px, relief trace --texel-density) judges in pixels.
  bool misses_in_pixels = false;
  // How the mesh's uv reaches the stage's uv input (a scene's pixels enter there): directly, or through a texcoord
  // node's tiling and offset (uv * uv_scale + uv_offset). uv_problem: why it cannot be followed (another node feeds it).
  glm::dvec2 uv_scale{1.0}, uv_offset{0.0};
  std::string uv_problem;
  // The height field the ground truth reads: the height node's parameters and its texture's wrap over `image`.
  HeightSampler sampler(const Image& image) const { return HeightSampler::from_graph(graph, height_node, &image); }
  // Depth and reference plane read again from the stage node (after --set or an edit changed them).
  void read_surface();
};
// The material with what feeds the stage's uv and view inputs unlinked (texture coordinates with tiling, a view
// from another node): the trace gives every ray its entry point and the view vector the ground truth uses.
Graph probe_graph(const Graph& g, int stage);
// `node` < 0: the material's one parallax node. Errors name the material's problem (no parallax stage, vertex
// displacement only, several stages, a height field not fed by a texture).
bool find_material_stage(const Graph& g, int node, MaterialStage* out, std::string* error);
// A stage's height field as the ground truth reads it: the height node feeding `stage` (its parameters and its
// texture's wrap) over `image`; false when the stage's field does not come from a height node with a texture.
bool height_of_stage(const Graph& g, int stage, int* height_node, std::string* texture_file);

// The ground truth for the probe's surface: exact_grid for n x n entry points at V, shifted for its reference plane.
std::vector<ExactHit> exact_for(const MaterialStage& s, const HeightSampler& h, int n, glm::dvec3 V);

// The one measurement pipeline: trace the stage the tracer holds (set from s.graph and s.stage) for n x n entry
// points, trace the exact answer for the same rays on s's surface (or take `exact` when the caller already has
// it: exact_for), compare, and keep the per-ray error for heat images.
struct Measurement {
  Image hits;                    // n x n x 4: u, v, d, fetches
  std::vector<ExactHit> exact;   // the ground truth for the same rays
  Metrics metrics;
  std::vector<double> error;     // per ray (row-major, j * n + i), texels; +inf where the result is not finite
};
bool measure(gl::Tracer& tracer, const MaterialStage& s, const HeightSampler& h, int n, glm::dvec3 V, Measurement* out,
             std::string* error, const std::vector<ExactHit>* exact = nullptr);

struct Setting {
  std::string method;
  std::map<std::string, Value> params;
  std::string label() const;  // "pom min_steps=8 max_steps=32"
};
// Whether s sets a parameter in screen pixels (named *_px, such as pyramidal's tolerance_px) above 0: its error in
// texels depends on the pixel's footprint, so the angle fit tries it under a budget in pixels only, and the exact
// check counts its misses in pixels.
bool in_screen_pixels(const Setting& s);

// The p-quantile of v by the metrics' rule: the value below which a fraction p of them lie, the largest of few (v is
// reordered; 0 when empty).
template <class T>
double percentile(std::vector<T>& v, double p) {
  if (v.empty()) return 0.0;
  size_t k = std::min(v.size() - 1, size_t(std::ceil(p * double(v.size()))) - (p > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return double(v[k]);
}

struct HeightMap {
  std::string name;
  Image image;
  // How a material reads it (bench --material): its height node's parameters (channel, invert, scale, bias,
  // tiling, offset), the texture's wrap and the stage's reference plane. Empty: the defaults.
  std::map<std::string, Value> height_params;
  std::string wrap = "repeat";
  double reference = 1.0;
};

// The azimuth of a single view when none is given: relief bench's cases and relief trace's default agree.
constexpr double kDefaultAzimuth = 30;

struct Options {
  bool quick = false;
  int grid = 128;                    // entry points per side for the error
  int width = 1920, height = 1080;   // the cost frame
  int warmup = 10, frames = 50;
  std::vector<double> angles = {0, 30, 60, 80, 85, 89};
  double azimuth = kDefaultAzimuth;
  double depth = 0.05;
  bool software = false;             // time with glFinish + clock (llvmpipe)
};
Options quick_options();

struct Case {
  Setting setting;
  std::string map;
  double angle = 0;
  Metrics metrics;
  double ms = 0, floor_ms = 0;  // frame time of the material, and of the floor pass in the same run
  double cost() const { return floor_ms > 0 ? ms / floor_ms : 0; }
};

std::vector<Setting> default_settings(bool quick);

// The material the sweep measures: texture "mem-<map.name>" -> height (node 2) -> the setting's stage (node 3, at
// `depth`) -> normal from height -> shade -> output.
Graph bench_graph(const Setting& s, const HeightMap& map, double depth);

// The pieces of a cost measurement, shared by the bench and the fit.
Graph floor_graph();                                       // shading only: the floor pass
// A plane that fills the frame with one texel of `tex` per pixel, seen from far along V (every pixel sees V).
Mesh screen_plane(int width, int height, const Image& tex);
// The screen-filling plane whose every pixel spans J in uv (J's columns: uv per pixel along x and y), e.g.
// plane_footprint(h, V, T): a plane at T texels per pixel seen along V, foreshortened by 1 / V.z along the view.
Mesh screen_plane(int width, int height, const glm::dmat2& J);
gl::RenderOptions frame_options(const Options& opt, const Mesh& plane, glm::dvec3 V);

// Runs the sweep on the current GL context. `progress` gets one line per case.
bool run(const Options& opt, const std::vector<HeightMap>& maps, const std::vector<Setting>& settings,
         std::vector<Case>* out, std::string* error, const std::function<void(const std::string&)>& progress = {});

// The watertight check (relief-gpu-bench --exact-check): each exact setting (a stage that traces a bake) traced on each
// map at every (angle, azimuth) on a grid of entry points, errors only (no timing). One row per case.
struct CheckRow {
  Setting setting;
  std::string map;
  double angle = 0, azimuth = 0;
  Metrics metrics;
  std::string skipped;  // why the device could not run the setting on this map (no views then): a failed check
};
// True when every row ran and no ray missed its first surface.
bool check_passed(const std::vector<CheckRow>& rows);
bool exact_check(const std::vector<HeightMap>& maps, const std::vector<Setting>& settings, const std::vector<double>& angles,
                 const std::vector<double>& azimuths, int grid, double depth, std::vector<CheckRow>* out, std::string* error,
                 const std::function<void(const std::string&)>& progress = {});
// The rows as CSV (method,setting,map,angle,azimuth,p99,max,wrong_surface,no_hit,early,non_finite) and a summary
// in Markdown: per setting, the rays on hidden surfaces, with no hit and stopped early, summed over every case, and
// the settings that were skipped, with the reason.
bool write_check(const std::filesystem::path& dir, const std::vector<CheckRow>& rows, const std::string& header,
                 int grid, std::string* error);

// An error's colour in heat images (the editor's compare mode, relief trace --scene): on a log scale, 0.01 (and less)
// dark blue, 1 yellow-green, 10 (and more) red.
void heat_color(double error, float* rgb);

// Angle bands for the Pareto fronts.
std::string angle_band(double angle);
// Pareto-optimal cases (lowest p95 error for their cost) per angle band, on cases averaged over the maps.
struct Summary {
  std::string band;
  Setting setting;
  double cost = 0, p95 = 0, mean = 0, wrong_surface = 0, fetches = 0;
  bool pareto = false;
};
std::vector<Summary> summarize(const std::vector<Case>& cases);

// The map-size sweep (relief bench --sizes, relief-gpu-bench --sizes): a generated, deterministic height map of
// size x size texels that holds the same content in uv at every size (a smooth base and cone-shaped spikes whose
// radii halve from 1/8 of the map octave by octave) plus the octaves that only the finer sizes resolve, down to
// spikes one texel wide: thin features at every scale. Named "size<N>".
Image sweep_map(int size);
// What the size sweep measures: the settings the stage files tag `@bench sweep` (the POM settings an exact stage
// has to beat, and every exact stage once).
std::vector<Setting> sweep_settings();
// Angles 30, 60, 80 and 89 deg, a 64^2 error grid and fewer frames (the dearest cases cost hundreds of floor
// passes); --quick: the quick frame and grid.
Options sweep_options(bool quick);

struct Provenance {
  std::string command, device, date;
};
bool write_results(const std::filesystem::path& dir, const std::vector<Case>& cases, const Provenance& p,
                   std::string* error);  // results.csv, results.json, results.md
// Runs gnuplot on dir/results.csv to make dir/pareto.png (one panel per angle band). False if gnuplot fails.
// Runs gnuplot on `script_text` (written into `scratch`, which is removed after); false with the reason when gnuplot
// fails or is missing.
bool run_gnuplot(const std::filesystem::path& scratch, const std::string& script_text, std::string* error);
bool plot(const std::filesystem::path& dir, std::string* error);
// The size sweep's view of dir/results.csv: dir/sizes.md (cost and p95 error against map size, per angle) and
// dir/sizes.png (cost against size, a panel per angle, a line per setting). False if the CSV holds no
// size<N> maps or gnuplot fails.
bool plot_sizes(const std::filesystem::path& dir, std::string* error);

}  // namespace relief::bench
