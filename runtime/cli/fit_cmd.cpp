// relief fit: the cheapest stage, or per-pixel dispatch, that meets a budget over a range of view angles.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "bench/fit.hpp"
#include "bench/scene_fit.hpp"
#include "gl/renderer.hpp"
#include "io/scene_io.hpp"
#include "cli/cli.hpp"
#include "core/model/graph_edit.hpp"
#include "core/model/material_io.hpp"
#include "core/model/registry.hpp"
#include "core/util/suggest.hpp"
#include "gl/context.hpp"
#include "io/image_io.hpp"

namespace relief::cli {

namespace fs = std::filesystem;

namespace {

const char* kFitHelp = R"(Usage: relief fit MATERIAL --view-angles MIN:MAX --budget TEXELS [-o FITTED.json]
                  [--budget-px PX --texel-density T] [--azimuths A,B,...] [--step DEG] [--grid N]
                  [--max-branches N] [--methods ID,ID,...] [--node ID] [--cost time|fetches] [--quick]

Measures, on this machine's GL device and on the material's own height field (its height node, texture wrap,
depth and reference plane), every parallax stage x the settings its stage file lists (@fit, else @bench):
the p99 hit error against the exact ground truth at every sampled view angle of MIN:MAX and every azimuth,
and the cost of the material's full shader with that setting (frame time / a floor pass timed in the same
run). It then chooses the cheapest cover of the range by at most --max-branches bands, each one setting
whose error is within the budget at every sampled angle of its band: one band is an ordinary stage, more
are a per-pixel dispatch by view angle (thresholds halfway between sampled angles). The fitted material is
then traced halfway between every pair of sampled angles and just either side of each threshold; a miss
takes that setting off there and the choice is made again.

Within the budget means: p99 hit error <= the budget, no hidden surface, nothing non-finite, at every
azimuth. It prints the candidates per angle band (cost, or the worst p99 where over budget), the choice,
the cheapest single setting, the check and what was ruled out. With -o it writes the fitted material: the
source material with only the stage's method and its own parameters changed (depth, reference plane, height
mapping, tiling and wrap stay). A budget that no setting meets at some angle is an error (exit 6) that
names the best reachable error.

  --view-angles MIN:MAX  degrees from the normal (default 0:80)
  --budget TEXELS        p99 hit error in texels of the height texture (default 0.5)
  --budget-px PX         a screen-space budget instead: PX pixels for a surface at --texel-density T
  --texel-density T      texels per pixel seen head-on; the budget at angle t is PX * T / cos(t)
  --azimuths A,B,...     degrees (default 0,45,...,315; --quick: 0,90,180,270)
  --step DEG             angle sampling (default 1)
  --grid N               entry points per side (default 48; --quick: 32)
  --max-branches N       bands of a dispatch (default 3; 1: a single stage)
  --methods ID,...       only these stages
  --node ID              the stage when the material has several
  --cost time|fetches    what cheapest means: the timed frame cost (default) or the mean height fetches
                         per pixel the trace counts (deterministic, for a device whose timer is not trusted)
  --quick                a smaller grid, fewer azimuths and a 320x180 cost frame (as relief bench --quick)
  --first-pass           the editor's first pass: --quick sampled every 2 deg, costs timed every 20 deg and a
                         quick check (halfway between the sampled angles, the fit's azimuths and grid)

The cost frame is 1920x1080 on a GPU, 640x360 on a CPU rasteriser (llvmpipe), 320x180 with --quick.

On a scene: relief fit MATERIAL --scene S.gltf [--camera NAME|all] --budget-px PX [--size WxH] [--compare] [-o F.json]
traces every candidate at every pixel each camera covers (its own uv, view vector and uv derivatives, as
relief trace --scene does) and chooses, for that scene, a footprint branch for the minified pixels (at least
0.5, 1, 2, 4 or 8 texels of the height map per pixel, whichever is cheapest) and view-angle bands for the
other pixels, each served by the setting that keeps every camera's p99 error in pixels within PX there, with
no hidden surface and all finite, at the least cost over the pixels it serves: each setting's render of the
scene timed through each camera against a floor pass, its time above the floor shared among the pixels by
their height fetches (--cost fetches: the fetches alone, deterministic). The fitted
material is then traced as generated at every camera (the check), and the scene is rendered through every
camera and timed against a floor pass in the same run: the scene fit and the single cheapest setting within
the budget at every pixel; with --compare also today's angle-only fit (this command without --scene, over
0 to the largest angle the cameras see, at PX pixels for a surface at 1 texel per pixel; its options
--quick, --azimuths, --step, --grid apply), traced on the scene too. --size: the traced and timed image
(default 320 wide with the camera's aspect, at most 1920). docs/SCENES.md, "The scene fit".
)";

std::vector<double> parse_list(const std::string& s, bool* ok) {
  std::vector<double> out;
  std::stringstream ss(s);
  *ok = true;
  for (std::string x; std::getline(ss, x, ',');) {
    double v;
    if (!parse_number(x, &v)) *ok = false;
    out.push_back(v);
  }
  if (out.empty()) *ok = false;
  return out;
}

// -o/--output: the fitted material, its texture paths made relative to where it is written; false after the message.
bool write_fitted(const Args& a, Graph fitted) {
  auto out = a.get("-o") ? a.get("-o") : a.get("--output");
  if (!out) return true;
  std::string err;
  fs::path target = fs::absolute(*out);
  rebase_textures(fitted, target.parent_path());
  if (!save_material(fitted, target, &err)) {
    std::fprintf(stderr, "relief fit: %s\n", err.c_str());
    return false;
  }
  std::printf("wrote %s\n", out->c_str());
  return true;
}

// --scene: the scene fit, its check, and the timed comparison.
int fit_on_scene(const Args& a, const std::string& path, const Graph& g, const bench::MaterialStage& ms, const Image& img,
                 gl::HeadlessContext& ctx, bench::FitOptions angle_options) {
  std::string err;
  for (const char* o : {"--budget", "--texel-density", "--first-pass", "--view-angles"})
    if (a.get(o) || a.has(o)) {
      std::fprintf(stderr, "relief fit: %s: with --scene the budget is --budget-px, each pixel's footprint and view angle the scene's own\n", o);
      return kUsage;
    }
  if (!a.get("--budget-px")) {
    std::fprintf(stderr, "relief fit: --scene needs --budget-px PX (the p99 hit error in screen pixels)\n");
    return kUsage;
  }
  if (!ms.uv_problem.empty()) {
    std::fprintf(stderr, "relief fit: %s: %s\n", path.c_str(), ms.uv_problem.c_str());
    return kUsage;
  }
  bench::SceneFitOptions o;
  o.budget_px = angle_options.budget_px;
  o.max_branches = angle_options.max_branches;
  o.methods = angle_options.methods;
  o.cost_by_time = !angle_options.cost_by_fetches;
  o.software = ctx.is_software();
  o.warmup = o.software ? 3 : 10;
  o.frames = o.software ? 9 : 50;
  int w = 320, h = 0;
  // Each candidate keeps its errors and fetches per pixel of every camera: the size is capped.
  if (!read_size(a, "fit", 1920, &w, &h)) return kUsage;
  Scene scene;
  if (!load_scene(*a.get("--scene"), &scene, &err)) {
    std::fprintf(stderr, "relief fit: %s\n", err.c_str());
    return kIoError;
  }
  std::vector<SceneCamera> cams;
  if (!pick_cameras(scene, a.get("--camera").value_or(""), "fit", &cams)) return kUsage;
  std::vector<bench::SceneView> views;
  for (const auto& c : cams) {
    bench::SceneView v;
    if (!bench::scene_view(scene, c, w, h, ms, img, &v, &err)) {
      std::fprintf(stderr, "relief fit: camera \"%s\": %s\n", c.name.c_str(), err.c_str());
      return kShaderError;
    }
    views.push_back(std::move(v));
  }
  o.scene = &scene;
  o.cameras = cams;
  auto loader = [](const fs::path& p, std::string* e) { return load_image(p, e); };
  std::printf("relief fit %s --scene %s on %s: %zu camera(s), %d pixels wide, budget %g px\n", path.c_str(), scene.file.c_str(),
              ctx.renderer().c_str(), cams.size(), w, o.budget_px);
  std::fflush(stdout);
  auto t0 = std::chrono::steady_clock::now();
  bench::SceneFitResult r;
  bool unreachable = false;
  bool fitted_ok = bench::fit_scene(g, ms, img, loader, views, o, &r, &err, &unreachable,
                                    [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
  double fit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!fitted_ok) {
    std::fprintf(stderr, "relief fit: %s: %s\n", path.c_str(), err.c_str());
    return unreachable ? kUnreachable : kShaderError;
  }
  std::printf("\n%s\nFit: %.0f s.\n", bench::scene_fit_report(r, views, o).c_str(), fit_s);
  // The comparison, timed in one run per camera: the floor pass, the scene fit, the single setting and (--compare)
  // today's angle-only fit.
  std::vector<bench::SceneEntry> entries = {{"scene fit", bench::scene_fitted(g, ms, r), {}, {}, {}}};
  if (r.single >= 0) entries.push_back({"single: " + r.candidates[r.single].setting.label(), bench::scene_single(g, ms, r), {}, {}, {}});
  if (a.has("--compare")) {
    angle_options.timing.software = ctx.is_software();
    std::fprintf(stderr, "relief fit: the angle-only fit for the comparison...\n");
    Graph angle_only;
    if (bench::angle_only_fit(g, ms, img, loader, angle_options, views, o.budget_px, &angle_only, &err))
      entries.push_back({"angle-only fit", angle_only, {}, {}, {}});
    else
      std::fprintf(stderr, "relief fit: the angle-only fit for the comparison: %s\n", err.c_str());
  }
  if (!bench::compare_on_scene(entries, views, o, ms, img, loader, &err)) {
    std::fprintf(stderr, "relief fit: %s\n", err.c_str());
    return kShaderError;
  }
  std::printf("\nComparison: each material's render of the scene through every camera, frame time / a floor pass timed in the same\n"
              "run (best of %d rounds, the order rotated), and its p99 error in pixels on the same pixels:\n\n%s", bench::kCompareRounds, bench::comparison_report(entries, views).c_str());
  std::printf("Device: %s / %s.\n", ctx.renderer().c_str(), ctx.version().c_str());
  if (!write_fitted(a, entries[0].graph)) return kIoError;
  return r.check_passed ? kOk : kUnreachable;
}

}  // namespace

int cmd_fit(const Args& a, const std::vector<std::string>&) {
  std::string err;
  if (a.positional.size() != 1) {
    std::fprintf(stderr, "relief fit: needs one MATERIAL (relief fit --help)\n");
    return kUsage;
  }
  bool first_pass = a.has("--first-pass");
  bool quick = a.has("--quick") || first_pass;
  bench::FitOptions o = first_pass ? bench::first_pass_fit_options() : quick ? bench::quick_fit_options() : bench::FitOptions{};
  if (auto v = a.get("--view-angles")) {
    size_t colon = v->find(':');
    double lo, hi;
    if (colon == std::string::npos || !parse_number(v->substr(0, colon), &lo) || !parse_number(v->substr(colon + 1), &hi) ||
        lo < 0 || hi > 89 || lo >= hi) {
      std::fprintf(stderr, "relief fit: --view-angles %s: expected MIN:MAX with 0 <= MIN < MAX <= 89\n", v->c_str());
      return kUsage;
    }
    o.min_angle = lo;
    o.max_angle = hi;
  }
  double grid = o.grid, branches = o.max_branches, node = -1;
  if (!read_numbers(a, "fit", {{"--budget", &o.budget, 1e-4, 1e6}, {"--budget-px", &o.budget_px, 1e-4, 1e6},
                               {"--texel-density", &o.texel_density, 1e-4, 1e6}, {"--step", &o.step, 0.05, 45},
                               {"--grid", &grid, 4, 512, true}, {"--max-branches", &branches, 1, 8, true},
                               {"--node", &node, 1, 1e9, true}}))
    return kUsage;
  if (!a.get("--scene") && (o.budget_px > 0) != (o.texel_density > 0)) {
    std::fprintf(stderr, "relief fit: --budget-px and --texel-density go together\n");
    return kUsage;
  }
  o.grid = int(grid);
  o.max_branches = int(branches);
  if (auto v = a.get("--cost")) {
    if (*v != "time" && *v != "fetches") {
      std::fprintf(stderr, "relief fit: --cost %s: expected time or fetches\n", v->c_str());
      return kUsage;
    }
    o.cost_by_fetches = *v == "fetches";
  }
  if (auto v = a.get("--azimuths")) {
    bool ok;
    o.azimuths = parse_list(*v, &ok);
    if (!ok) {
      std::fprintf(stderr, "relief fit: --azimuths %s: expected degrees separated by commas\n", v->c_str());
      return kUsage;
    }
  }
  if (auto v = a.get("--methods")) {
    std::stringstream ss(*v);
    const Registry& reg = Registry::instance();
    for (std::string id; std::getline(ss, id, ',');) {
      const NodeType* t = reg.find(id);
      if (!t || !t->single_stage() || t->family != Family::Parallax) {
        std::vector<std::string> ids;
        for (const NodeType* x : reg.of_family(Family::Parallax))
          if (x->single_stage()) ids.push_back(x->id);
        std::fprintf(stderr, "relief fit: --methods: %s is not a parallax stage%s (relief methods)\n", id.c_str(),
                     did_you_mean(id, ids).c_str());
        return kUsage;
      }
      o.methods.push_back(id);
    }
  }
  const std::string& path = a.positional[0];
  Graph g;
  std::string label;
  if (int rc = load_graph(path, &g, &label)) return rc;
  bench::MaterialStage ms;
  if (!bench::find_material_stage(g, int(node), &ms, &err)) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), err.c_str());
    return kUsage;  // a valid material the command cannot apply to as asked (vertex displacement, --node)
  }
  auto img = load_image(g.resolve(ms.texture), &err);
  if (!img) {
    std::fprintf(stderr, "relief fit: %s\n", err.c_str());
    return kIoError;
  }
  auto ctx = gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief fit: %s\n", err.c_str());
    return kNoGpuContext;
  }
  o.timing.software = ctx->is_software();
  if (a.get("--scene")) return fit_on_scene(a, path, g, ms, *img, *ctx, o);
  for (const char* so : {"--camera", "--size", "--compare"})
    if (a.get(so) || a.has(so)) {
      std::fprintf(stderr, "relief fit: %s: needs --scene S.gltf\n", so);
      return kUsage;
    }
  if (o.timing.software && !quick) {
    // A CPU rasteriser: a smaller cost frame, more of them for a steadier median.
    o.timing.width = 640;
    o.timing.height = 360;
    o.timing.warmup = 3;
    o.timing.frames = 9;
  }
  bench::Fitter fit(g, ms, *img, [](const fs::path& p, std::string* e) { return load_image(p, e); }, o);
  std::printf("relief fit %s on %s: %zu candidate settings, %zu view angles\n", path.c_str(), ctx->renderer().c_str(),
              fit.result().candidates.size(), fit.result().angles.size());
  std::fflush(stdout);
  auto t0 = std::chrono::steady_clock::now();
  std::string last;
  int last_pct = -1;
  bool estimated = false;
  while (!fit.done()) {
    if (!fit.step(&err)) {
      std::printf("\n%s\n", fit.report().c_str());  // what was measured, and ruled out, before it stopped
      std::fprintf(stderr, "relief fit: %s: %s\n", path.c_str(), err.c_str());
      return fit.budget_unreachable() ? kUnreachable : kShaderError;
    }
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!estimated && fit.estimate_ready()) {
      // Once every candidate was compiled and measured at the first angle, the time model has what it needs.
      std::fprintf(stderr, "relief fit: estimated %.0f s in all (%.0f s so far)\n", s + fit.remaining_s(), s);
      estimated = true;
    }
    int pct = int(100 * fit.progress());
    std::string st = fit.status();
    if (st != last || pct >= last_pct + 10) {
      std::fprintf(stderr, "[%3d%%, %.0f s, ~%.0f s left] %s\n", pct, s, fit.remaining_s(), st.c_str());
      last = st;
      last_pct = pct;
    }
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("\n%s\nDevice: %s / %s; %.0f s.\n", fit.report().c_str(), ctx->renderer().c_str(), ctx->version().c_str(), s);
  if (!write_fitted(a, fit.fitted())) return kIoError;
  return kOk;
}

Command fit_command() {
  return {"fit",
          "  fit MATERIAL --view-angles MIN:MAX --budget TEXELS [-o FITTED.json]\n"
          "                                 the cheapest stage, or per-pixel dispatch by view angle, within the budget\n"
          "  fit MATERIAL --scene S.gltf --budget-px PX [-o FITTED.json]\n"
          "                                 the same for the pixels a scene's cameras see (footprint and angle branches)\n",
          kFitHelp,
          {"--view-angles", "--budget", "--budget-px", "--texel-density", "--azimuths", "--step", "--grid", "--max-branches",
           "--methods", "--node", "--cost", "--scene", "--camera", "--size", "-o", "--output"},
          {"--quick", "--first-pass", "--compare"},
          cmd_fit};
}

}  // namespace relief::cli
