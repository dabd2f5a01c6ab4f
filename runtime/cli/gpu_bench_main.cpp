// relief-gpu-bench: `relief bench` and `relief fit` for the GPU machine. It links the core, GL and the benchmark
// only (no image library), and reads images as raw floats that `relief bench --write-raw DIR` prepared (with
// --material: every texture of that material, named by the texture file's stem).
//
//   relief-gpu-bench --maps RAWDIR --out DIR [--quick]
//       the sweep of relief bench over the raw height maps
//   relief-gpu-bench --exact-check --maps RAWDIR --out DIR [--check-angles A,A...] [--azimuths A,A...] [--grid N]
//                    [--depth D] [--tolerance-px P]
//       the watertight check: every exact stage (the size sweep's settings) traced on each raw map at every angle
//       and azimuth against the ground truth; writes DIR/check.csv and check.md (rays on hidden surfaces, with no
//       hit, stopped early, the worst ray's error in pixels); exits 7 if a ray missed its first surface or a stage
//       could not run. --tolerance-px P: instead, the exact stages that take a tolerance in pixels, at P, their rays
//       standing for a plane's pixels at one texel per pixel (a miss is one over a texel and over a pixel)
//   relief-gpu-bench --bake-timing N,N...
//       every bake of an N x N generated map (the size sweep's) on the GPU (compute shaders) and on this machine's
//       CPU cores, with the GPU result checked against the CPU's; prints a table
//   relief-gpu-bench --sizes N,N... --out DIR [--quick]
//       relief bench --sizes: the map-size sweep over generated maps (made here: no raw maps needed); writes
//       DIR/sizes.md beside the results (the plot is made elsewhere: relief bench --plot DIR)
//   relief-gpu-bench --fit MATERIAL --textures RAWDIR [--view-angles MIN:MAX] [--budget TEXELS | --budget-px PX
//                    --texel-density T] [--quick] [-o FITTED.json] [--single-out ONE.json]
//       relief fit on this device (the material's textures read from RAWDIR/<stem>.raw); --single-out writes the
//       material with the cheapest one setting that meets the budget over the whole range
//   relief-gpu-bench --fit MATERIAL --textures RAWDIR --scene F.rscene --budget-px PX [--width W] [--compare] [--quick]
//                    [--out DIR]
//       relief fit --scene on this device: the scene (`relief scene S.gltf --write-raw F.rscene`) fitted through each
//       of its cameras at W pixels wide (default 320), costs by timed renders, the check, and the timed comparison with
//       the single cheapest setting and (--compare) the angle-only fit; writes DIR/scene_fit.md and the materials
//   relief-gpu-bench --time MATERIAL[,MATERIAL...] --textures RAWDIR [--angles MIN:MAX:STEP|A,A...] [--quick]
//                    [--foreshortened] --out DIR
//       each material's full shader timed on the screen-filling plane at every angle, as a ratio to the floor
//       pass timed in the same run (--quick: 15 frames a case instead of 50); writes DIR/time.md and DIR/time.csv.
//       The plane has one texel per pixel along both screen axes (the bench's frame); --foreshortened: one texel
//       per pixel across the view and 1 / cos(angle) along it, a plane at one texel per pixel seen at that angle
// A texture named sizeN (N a number) with no RAWDIR/sizeN.raw is the size sweep's generated N x N map, made here
// (a 4096^2 map is 64 MiB of floats: more than a call to the GPU machine carries).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "bench/bench.hpp"
#include "bench/fit.hpp"
#include "bench/scene_fit.hpp"
#include "core/geometry/scene_raw.hpp"
#include "core/model/material_io.hpp"
#include "core/model/registry.hpp"
#include "core/model/validate.hpp"
#include "core/util/diagnostics.hpp"
#include "core/util/paths.hpp"
#include "core/util/raw_image.hpp"
#include "bake/bake.hpp"
#include "gl/context.hpp"
#include "gl/gpu_bake.hpp"
#include "gl/renderer.hpp"

namespace fs = std::filesystem;

namespace {

const char* kUsage =
    "Usage: relief-gpu-bench [--stages DIR]... --maps RAWDIR --out DIR [--quick]\n"
    "       relief-gpu-bench --sizes N,N... --out DIR [--quick]\n"
    "       relief-gpu-bench --exact-check --maps RAWDIR --out DIR [--check-angles A,A...] [--azimuths A,A...] [--grid N] [--depth D] [--tolerance-px P]\n"
    "       relief-gpu-bench --bake-timing N,N...\n"
    "       relief-gpu-bench --fit MATERIAL --textures RAWDIR [--view-angles MIN:MAX] [--budget TEXELS | --budget-px PX --texel-density T] [--quick] [-o FITTED.json] [--single-out ONE.json]\n"
    "       relief-gpu-bench --time MATERIAL[,MATERIAL...] --textures RAWDIR [--angles MIN:MAX:STEP|A,A...] [--quick] [--foreshortened] --out DIR\n"
    "       relief-gpu-bench --fit MATERIAL --textures RAWDIR --scene F.rscene --budget-px PX [--width W] [--compare] [--quick] [--out DIR]\n"
    "--stages DIR (repeatable) and RELIEF_STAGES (':'-separated) add user stage folders, as for relief: their stages\n"
    "are timed with their @bench settings in the sweeps, and can be fitted and timed by material.\n";

std::string now_utc() {
  std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return date;
}

// Textures by file stem from the raw folder.
// A stem sizeN with no raw file is the size sweep's generated N x N map.
relief::gl::ImageLoader raw_loader(const fs::path& dir) {
  return [dir](const fs::path& p, std::string* e) -> std::optional<relief::Image> {
    const std::string stem = p.stem().string();
    const fs::path file = dir / (stem + ".raw");
    std::error_code ec;
    if (stem.size() > 4 && stem.compare(0, 4, "size") == 0 && !fs::exists(file, ec)) {
      char* end = nullptr;
      long n = std::strtol(stem.c_str() + 4, &end, 10);
      if (*end == 0 && n >= 4 && n <= 8192) return relief::bench::sweep_map(int(n));
    }
    return relief::load_raw(file, e);
  };
}

// The material, validated as relief validates it (a type no stage declares is named, with the folders searched and
// how to add one); its textures are not looked for, since they travel as raw files beside it.
std::optional<relief::Graph> load(const std::string& path) {
  relief::LoadResult r = relief::load_material(path);
  for (const auto& d : r.diagnostics) std::fprintf(stderr, "%s\n", relief::format(d).c_str());
  if (!r.graph || relief::has_errors(r.diagnostics)) return std::nullopt;
  relief::ValidateOptions vo;
  vo.check_textures = false;
  relief::Diagnostics v = relief::validate(*r.graph, path, vo);
  for (const auto& d : v)
    if (d.severity == relief::Diagnostic::Severity::Error) std::fprintf(stderr, "%s\n", relief::format(d).c_str());
  if (relief::has_errors(v)) return std::nullopt;
  return r.graph;
}

// Every RAWDIR/*.raw as a height map named by its stem, the maps sorted by name; false (and a message) on a bad file.
bool read_raw_maps(const std::string& dir, std::vector<relief::bench::HeightMap>* maps) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".raw") continue;
    std::string err;
    auto img = relief::load_raw(e.path(), &err);
    if (!img) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return false;
    }
    maps->push_back({e.path().stem().string(), *img});
  }
  if (ec) {
    std::fprintf(stderr, "relief-gpu-bench: %s: %s\n", dir.c_str(), ec.message().c_str());
    return false;
  }
  std::sort(maps->begin(), maps->end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return true;
}

int run_sweep(const std::string& maps_dir, const std::vector<int>& sizes, const std::string& out_dir, bool quick,
              const std::string& command) {
  std::vector<relief::bench::HeightMap> maps;
  for (int n : sizes) maps.push_back({"size" + std::to_string(n), relief::bench::sweep_map(n)});
  if (!maps_dir.empty() && !read_raw_maps(maps_dir, &maps)) return 3;
  std::string err;
  auto ctx = relief::gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 4;
  }
  relief::bench::Options opt = !sizes.empty() ? relief::bench::sweep_options(quick)
                               : quick ? relief::bench::quick_options() : relief::bench::Options{};
  opt.software = ctx->is_software();
  std::vector<relief::bench::Case> cases;
  auto t0 = std::chrono::steady_clock::now();
  if (!relief::bench::run(opt, maps, !sizes.empty() ? relief::bench::sweep_settings() : relief::bench::default_settings(quick), &cases, &err,
                          [](const std::string& l) { std::printf("%s\n", l.c_str()); std::fflush(stdout); })) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 5;
  }
  relief::bench::Provenance p{command, ctx->renderer() + " / " + ctx->version(), now_utc()};
  if (!relief::bench::write_results(out_dir, cases, p, &err)) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 3;
  }
  // sizes.md is written before the plot is tried (there is no gnuplot on the GPU machine).
  if (!sizes.empty()) relief::bench::plot_sizes(out_dir, &err);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%zu cases in %.0f s on %s; results in %s\n", cases.size(), s, p.device.c_str(), out_dir.c_str());
  return 0;
}

std::vector<double> number_list(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) {
    char* end = nullptr;
    double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end || !std::isfinite(v)) return {};
    out.push_back(v);
  }
  return out;
}

// The exact check's settings: the size sweep's exact stages; with a tolerance, those of them that take one, at it.
std::vector<relief::bench::Setting> check_settings(double tolerance_px) {
  std::vector<relief::bench::Setting> out = relief::bench::sweep_settings();
  if (tolerance_px <= 0) return out;
  std::vector<relief::bench::Setting> bounded;
  for (auto s : out) {
    const relief::NodeType* t = relief::Registry::instance().find(s.method);
    if (!t || t->bake.empty() || !t->param("tolerance_px")) continue;
    s.params["tolerance_px"] = relief::Value::f(tolerance_px);
    bounded.push_back(s);
  }
  return bounded;
}

int run_exact_check(const std::string& maps_dir, const std::string& out_dir, const std::vector<double>& angles,
                    const std::vector<double>& azimuths, int grid, double depth, double tolerance_px,
                    const std::string& command) {
  std::vector<relief::bench::HeightMap> maps;
  if (!read_raw_maps(maps_dir, &maps)) return 3;
  std::string err;
  auto ctx = relief::gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 4;
  }
  std::vector<relief::bench::CheckRow> rows;
  auto t0 = std::chrono::steady_clock::now();
  if (!relief::bench::exact_check(maps, check_settings(tolerance_px), angles, azimuths, grid, depth, &rows, &err,
                                  [](const std::string& l) { std::printf("%s\n", l.c_str()); std::fflush(stdout); })) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 5;
  }
  char header[512];
  std::snprintf(header, sizeof header, "`%s` on %s / %s, %s: %dx%d rays per view, depth %g", command.c_str(),
                ctx->renderer().c_str(), ctx->version().c_str(), now_utc().c_str(), grid, grid, depth);
  if (!relief::bench::write_check(out_dir, rows, header, grid, &err)) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 3;
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bool passed = relief::bench::check_passed(rows);
  std::printf("%zu cases in %.0f s; %s/check.md%s\n", rows.size(), s, out_dir.c_str(),
              passed ? "" : ": the check failed (a ray missed its first surface, or a stage was skipped)");
  return passed ? 0 : 7;
}

int run_bake_timing(const std::vector<int>& sizes) {
  std::string err;
  auto ctx = relief::gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 4;
  }
  std::printf("Device: %s / %s; %s; CPU: %u threads\n\n", ctx->renderer().c_str(), ctx->version().c_str(), now_utc().c_str(),
              std::thread::hardware_concurrency());
  std::printf("| map | bake | GPU, from the uploaded height texture (ms, best of 3) | of which the CPU side before the dispatches (ms) | of which submitted by (ms) | the device's dispatches (ms, timer query) | GPU, uploading the image first (ms, best of 3) | GPU first, from the texture (ms) | shader compile (ms, first) | CPU (ms) | max difference |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int n : sizes) {
    relief::Image img = relief::bench::sweep_map(n);
    relief::HeightSampler h;
    h.image = &img;
    // The texture the renderer samples and bakes from, uploaded before the bakes as the renderer does.
    relief::gl::Texture tex = relief::gl::upload_texture(img, h.wrap);
    glFinish();
    for (const relief::BakeKind& kind : relief::bake_kinds()) {
      relief::BakeInfo info;
      info.kind = kind.name;
      info.slices = 16;
      double first = 0, best = 1e30, compile = 0, prepare = 0, submit = 0, device = 0, with_upload = 1e30;
      relief::gl::GpuBakeResult r;
      // The two paths in turn, so that both see the device in the same state (its clocks fall while the CPU
      // column runs); the first run compiles the programs and is reported apart.
      for (int rep = 0; rep < 4; ++rep) {
        relief::gl::GpuBakeResult u;
        if (!relief::gl::gpu_bake(info, h, tex.id(), &r, &err) || !relief::gl::gpu_bake(info, h, &u, &err)) {
          std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
          return 5;
        }
        if (rep == 0) {
          first = r.milliseconds, compile = r.compile_milliseconds;
          continue;
        }
        if (r.milliseconds < best)
          best = r.milliseconds, prepare = r.prepare_milliseconds, submit = r.submit_milliseconds, device = r.gpu_milliseconds;
        with_upload = std::min(with_upload, u.milliseconds);
      }
      relief::Image g = relief::gl::read_back(r);
      relief::BakeResult cpu;
      if (!relief::bake(info, h, &cpu, &err, false)) {
        std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
        return 5;
      }
      double diff = g.pixels.size() == cpu.image.pixels.size() ? 0 : INFINITY;
      for (size_t p = 0; std::isfinite(diff) && p < g.pixels.size(); ++p) {
        double a = cpu.image.pixels[p], b = g.pixels[p];
        diff = std::max(diff, std::abs(a - b) / std::max(1e-6, std::abs(a)));
      }
      size_t differing = 0;
      for (size_t p = 0; p < g.pixels.size() && p < cpu.image.pixels.size(); ++p) differing += g.pixels[p] != cpu.image.pixels[p];
      std::printf("| %d\u00b2 | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.1f | %.0f | %.2g (relative), %zu of %zu values differ |\n",
                  n, kind.name, best, prepare, submit, device, with_upload, first, compile, cpu.milliseconds, diff, differing, g.pixels.size());
      std::fflush(stdout);
    }
  }
  // An edited height map to the first frame drawn with it: what the editor does on a hot reload of the image
  // (forget its textures and bakes, rebuild, draw), on the renderer's bake path (the GPU where it has compute).
  std::printf("\n| map | stage | edit to first frame (ms, median of 5) | bake in it |\n|---|---|---|---|\n");
  for (int n : sizes) {
    if (n > 2048) continue;
    relief::bench::HeightMap map{"size" + std::to_string(n), relief::bench::sweep_map(n)};
    int edits = 0;
    relief::gl::Renderer renderer([&](const fs::path& p, std::string* e) -> std::optional<relief::Image> {
      if (p.filename().string() != "mem-" + map.name) {
        if (e) *e = "no such map";
        return std::nullopt;
      }
      relief::Image img = map.image;
      img.at(edits % n, (edits * 7) % n, 0) = 1.0f;  // each edit raises one more texel
      return img;
    });
    relief::CodegenOptions no_check;
    no_check.check_textures = false;
    relief::bench::Options opt;
    opt.software = ctx->is_software();
    relief::Mesh plane = relief::bench::screen_plane(opt.width, opt.height, map.image);
    // The exact stages (those that trace a bake) as the size sweep runs them.
    for (const relief::bench::Setting& st : relief::bench::sweep_settings()) {
      const relief::NodeType* type = relief::Registry::instance().find(st.method);
      if (!type || type->bake.empty()) continue;
      const std::string stage = st.method;
      relief::Graph g = relief::bench::bench_graph(st, map, 0.05);
      double frame = 0;
      if (!renderer.set_material(g, "edit", &err, no_check) ||
          !renderer.time_frames(relief::bench::frame_options(opt, plane, relief::view_vector(60, 30)), 2, 3, true, &frame, &err)) {
        std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
        return 5;
      }
      std::vector<double> t;
      std::string baked;
      for (int rep = 0; rep < 5; ++rep) {
        ++edits;
        auto t0 = std::chrono::steady_clock::now();
        renderer.forget_texture("mem-" + map.name);
        relief::gl::BuildReport rep_out;
        if (!renderer.set_material(g, "edit", &err, no_check, &rep_out) ||
            !renderer.time_frames(relief::bench::frame_options(opt, plane, relief::view_vector(60, 30)), 0, 1, true, &frame, &err)) {
          std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
          return 5;
        }
        t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        baked = rep_out.gpu_bakes.empty() ? "on the CPU" : "GPU " + rep_out.gpu_bakes[0];
      }
      std::sort(t.begin(), t.end());
      std::printf("| %d\u00b2 | %s | %.1f | %s |\n", n, stage.c_str(), t[2], baked.c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}

// What a fit starts from: the material, its probe, its height map (from the raw folder) and a GL context.
struct FitInputs {
  std::optional<relief::Graph> graph;
  relief::bench::MaterialStage stage;
  std::optional<relief::Image> height;
  std::unique_ptr<relief::gl::HeadlessContext> ctx;
  relief::gl::ImageLoader loader;
};
// 0, or the exit code after the message.
int fit_inputs(const std::string& material, const std::string& textures, FitInputs* in) {
  in->graph = load(material);
  if (!in->graph) return 1;
  std::string err;
  if (!relief::bench::find_material_stage(*in->graph, -1, &in->stage, &err)) {
    std::fprintf(stderr, "%s: %s\n", material.c_str(), err.c_str());
    return 1;
  }
  in->loader = raw_loader(textures);
  in->height = in->loader(in->graph->resolve(in->stage.texture), &err);
  if (!in->height) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 3;
  }
  in->ctx = relief::gl::HeadlessContext::create(&err);
  if (!in->ctx) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 4;
  }
  return 0;
}

// --fit MATERIAL --scene F.rscene: the scene fit on this device (costs by time), its check, and the timed comparison
// with the single cheapest setting and (--compare) today's angle-only fit, every camera of the raw scene.
int run_scene_fit(const std::string& material, const std::string& textures, const std::string& scene_file, double budget_px,
                  int w, relief::bench::FitOptions angle_options, bool compare, const std::string& out_dir, const std::string& command) {
  namespace bench = relief::bench;
  FitInputs in;
  if (int rc = fit_inputs(material, textures, &in)) return rc;
  const relief::bench::MaterialStage& ms = in.stage;
  const relief::gl::ImageLoader& loader = in.loader;
  std::string err;
  if (!ms.uv_problem.empty()) {
    std::fprintf(stderr, "%s: %s\n", material.c_str(), ms.uv_problem.c_str());
    return 1;
  }
  relief::Scene scene;
  if (!relief::load_raw_scene(scene_file, &scene, &err)) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 3;
  }
  bench::SceneFitOptions o;
  o.budget_px = budget_px;
  o.cost_by_time = true;
  o.software = in.ctx->is_software();
  o.warmup = o.software ? 3 : 10;
  o.frames = o.software ? 9 : 50;
  o.scene = &scene;
  o.cameras = scene.cameras.empty() ? std::vector<relief::SceneCamera>{scene.framing_camera()} : scene.cameras;
  std::vector<bench::SceneView> views;
  for (const auto& c : o.cameras) {
    bench::SceneView v;
    if (!bench::scene_view(scene, c, w, 0, ms, *in.height, &v, &err)) {
      std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
      return 5;
    }
    views.push_back(std::move(v));
  }
  auto t0 = std::chrono::steady_clock::now();
  bench::SceneFitResult r;
  bool unreachable = false;
  if (!bench::fit_scene(*in.graph, ms, *in.height, loader, views, o, &r, &err, &unreachable,
                        [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); })) {
    std::fprintf(stderr, "relief-gpu-bench: %s: %s\n", material.c_str(), err.c_str());
    return unreachable ? 6 : 5;
  }
  double fit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<bench::SceneEntry> entries = {{"scene fit", bench::scene_fitted(*in.graph, ms, r), {}, {}, {}}};
  if (r.single >= 0) entries.push_back({"single: " + r.candidates[r.single].setting.label(), bench::scene_single(*in.graph, ms, r), {}, {}, {}});
  if (compare) {
    angle_options.timing.software = o.software;
    if (!o.software && !angle_options.timing.quick) angle_options.timing.warmup = 5, angle_options.timing.frames = 15;
    relief::Graph angle_only;
    if (bench::angle_only_fit(*in.graph, ms, *in.height, loader, angle_options, views, budget_px, &angle_only, &err))
      entries.push_back({"angle-only fit", angle_only, {}, {}, {}});
    else
      std::fprintf(stderr, "relief-gpu-bench: the angle-only fit: %s\n", err.c_str());
  }
  if (!bench::compare_on_scene(entries, views, o, ms, *in.height, loader, &err)) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 5;
  }
  std::string text = "# " + command + "\n\nDevice: " + in.ctx->renderer() + " / " + in.ctx->version() + "; " + now_utc() + "; fit " +
                     std::to_string(int(fit_s)) + " s, " + std::to_string(w) + " pixels wide.\n\n```\n" +
                     bench::scene_fit_report(r, views, o) + "```\n\n" + bench::comparison_report(entries, views);
  std::fputs(text.c_str(), stdout);
  if (!out_dir.empty()) {
    fs::create_directories(out_dir);
    std::ofstream(fs::path(out_dir) / "scene_fit.md") << text;
    for (size_t k = 0; k < entries.size(); ++k) {
      std::string name = k == 0 ? "fitted.json" : k == 1 && r.single >= 0 ? "single.json" : "angle_only.json";
      if (!relief::save_material(entries[k].graph, fs::path(out_dir) / name, &err)) std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    }
  }
  return r.check_passed ? 0 : 6;
}

int run_fit(const std::string& material, const std::string& textures, relief::bench::FitOptions o, const std::string& out,
            const std::string& single_out) {
  FitInputs in;
  if (int rc = fit_inputs(material, textures, &in)) return rc;
  auto& g = in.graph;
  auto& ms = in.stage;
  auto& img = in.height;
  auto& ctx = in.ctx;
  auto& loader = in.loader;
  std::string err;
  o.timing.software = ctx->is_software();
  if (!o.timing.software && !o.timing.quick) o.timing.warmup = 5, o.timing.frames = 15;  // 1920x1080 timer queries
  relief::bench::Fitter fit(*g, ms, *img, loader, o);
  auto t0 = std::chrono::steady_clock::now();
  while (!fit.done())
    if (!fit.step(&err)) {
      std::printf("%s\n", fit.report().c_str());
      std::fprintf(stderr, "relief-gpu-bench: %s: %s\n", material.c_str(), err.c_str());
      return 6;
    }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("relief fit %s\n%s\nDevice: %s / %s; %s; %.0f s.\n", material.c_str(), fit.report().c_str(),
              ctx->renderer().c_str(), ctx->version().c_str(), now_utc().c_str(), s);
  if (!out.empty()) {
    relief::Graph fitted = fit.fitted();
    if (!relief::save_material(fitted, out, &err)) {
      std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
      return 3;
    }
    std::printf("wrote %s\n", out.c_str());
  }
  if (!single_out.empty()) {
    if (!relief::save_material(fit.single(), single_out, &err)) {
      std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
      return 3;
    }
    std::printf("wrote %s\n", single_out.c_str());
  }
  return 0;
}

int run_time(const std::vector<std::string>& materials, const std::string& textures, const std::vector<double>& angles,
             bool quick, bool foreshortened, const std::string& out_dir, const std::string& command) {
  std::string err;
  auto ctx = relief::gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 4;
  }
  relief::bench::Options opt;
  opt.software = ctx->is_software();
  if (opt.software) opt.width = 640, opt.height = 360, opt.warmup = 3, opt.frames = 9;
  else if (quick) opt.warmup = 5, opt.frames = 15;
  auto loader = raw_loader(textures);
  relief::gl::Renderer renderer(loader);
  relief::CodegenOptions no_check;
  no_check.check_textures = false;
  std::vector<relief::Graph> graphs;
  std::optional<relief::Image> first;
  for (const auto& m : materials) {
    auto g = load(m);
    if (!g) return 1;
    relief::bench::MaterialStage ms;
    if (!relief::bench::find_material_stage(*g, -1, &ms, &err)) {
      std::fprintf(stderr, "%s: %s\n", m.c_str(), err.c_str());
      return 1;
    }
    if (!first) first = loader(g->resolve(ms.texture), &err);
    if (!first) {
      std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
      return 3;
    }
    graphs.push_back(*g);
  }
  // One plane per angle: the bench's frame (one texel per pixel along both screen axes), or with --foreshortened a
  // plane at one texel per pixel seen at that angle (1 / cos texels per pixel along the view; bench::plane_footprint,
  // the footprint the grid traces give their rays).
  const double az = relief::bench::kDefaultAzimuth;
  relief::HeightSampler hs;
  hs.image = &*first;
  std::vector<relief::Mesh> planes;
  for (double a : angles)
    planes.push_back(foreshortened ? relief::bench::screen_plane(opt.width, opt.height,
                                                                 relief::bench::plane_footprint(hs, relief::view_vector(a, az), 1.0))
                                   : relief::bench::screen_plane(opt.width, opt.height, *first));
  // Rounds alternate the materials so that drift in the device's clocks falls on all of them alike.
  const int rounds = 3;
  std::vector<std::vector<double>> ms(materials.size(), std::vector<double>(angles.size(), 1e300));
  std::vector<double> floor_ms(angles.size(), 1e300);
  for (int r = 0; r < rounds; ++r) {
    if (!renderer.set_material(relief::bench::floor_graph(), "floor", &err, no_check)) return 5;
    for (size_t i = 0; i < angles.size(); ++i) {
      double t;
      if (!renderer.time_frames(relief::bench::frame_options(opt, planes[i], relief::view_vector(angles[i], az)), opt.warmup,
                                opt.frames, opt.software, &t, &err))
        return 5;
      floor_ms[i] = std::min(floor_ms[i], t);
    }
    for (size_t m = 0; m < graphs.size(); ++m) {
      if (!renderer.set_material(graphs[m], materials[m], &err, no_check)) {
        std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
        return 5;
      }
      for (size_t i = 0; i < angles.size(); ++i) {
        double t;
        if (!renderer.time_frames(relief::bench::frame_options(opt, planes[i], relief::view_vector(angles[i], az)),
                                  opt.warmup, opt.frames, opt.software, &t, &err))
          return 5;
        ms[m][i] = std::min(ms[m][i], t);
      }
    }
  }
  std::ostringstream md, csv;
  md << "Command: `" << command << "`  \nDevice: " << ctx->renderer() << " / " << ctx->version() << "  \nDate: " << now_utc()
     << "\n\nCost: frame time of the material's full shader on a plane filling a " << opt.width << "x" << opt.height
     << " frame seen at one view angle (azimuth 30 deg), "
     << (foreshortened ? "at one texel per pixel across the view and 1/cos(angle) along it (--foreshortened)"
                       : "at one texel per pixel along both screen axes")
     << ", divided by the floor pass timed in the same run (best of " << rounds << " rounds, each the median of "
     << opt.frames << " frames).\n\n| angle |";
  csv << "material,angle,ms,floor_ms,cost\n";
  for (const auto& m : materials) md << " " << fs::path(m).stem().string() << " |";
  md << "\n|---|";
  for (size_t m = 0; m < materials.size(); ++m) md << "---|";
  md << "\n";
  std::vector<double> mean(materials.size(), 0.0);
  for (size_t i = 0; i < angles.size(); ++i) {
    md << "| " << angles[i] << " |";
    for (size_t m = 0; m < materials.size(); ++m) {
      double c = ms[m][i] / floor_ms[i];
      mean[m] += c / double(angles.size());
      char b[64];
      std::snprintf(b, sizeof b, " %.2f |", c);
      md << b;
      csv << fs::path(materials[m]).stem().string() << "," << angles[i] << "," << ms[m][i] << "," << floor_ms[i] << "," << c << "\n";
    }
    md << "\n";
  }
  md << "| mean |";
  for (double m : mean) {
    char b[64];
    std::snprintf(b, sizeof b, " **%.2f** |", m);
    md << b;
  }
  md << "\n";
  fs::create_directories(out_dir);
  std::ofstream(fs::path(out_dir) / "time.md") << md.str();
  std::ofstream(fs::path(out_dir) / "time.csv") << csv.str();
  std::fputs(md.str().c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Textures come from the raw folder by file stem: where a material's paths point does not matter here.
  relief::set_trust_texture_paths(true);
  std::string bake_timing, sizes_arg, maps_dir, out_dir, fit, time, textures, out_file, single_out, view_angles = "0:80", angles = "0:80:5";
  std::string scene_file;
  double budget_px = 0, texel_density = 0, scene_width = 320, tolerance_px = 0;
  bool compare = false;
  std::string check_angles = "0,30,45,60,70,75,79.5,80,85,89", azimuths = "0,30,45,60,75";
  double budget = 0.5, depth = 0.05, grid = 128;
  bool quick = false, exact_check = false, foreshortened = false;
  std::string command = "relief-gpu-bench";
  std::vector<fs::path> stage_dirs = relief::Registry::stage_dirs_from_environment();
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    command += " " + a;
    auto value = [&](std::string* v) {
      if (i + 1 >= argc) return false;
      *v = argv[++i];
      command += std::string(" ") + argv[i];
      return true;
    };
    std::string b;
    bool ok = true;
    if (a == "--stages") ok = value(&b) && (stage_dirs.push_back(b), true);
    else if (a == "--maps") ok = value(&maps_dir);
    else if (a == "--sizes") ok = value(&sizes_arg);
    else if (a == "--bake-timing") ok = value(&bake_timing);
    else if (a == "--out") ok = value(&out_dir);
    else if (a == "--fit") ok = value(&fit);
    else if (a == "--time") ok = value(&time);
    else if (a == "--textures") ok = value(&textures);
    else if (a == "-o") ok = value(&out_file);
    else if (a == "--single-out") ok = value(&single_out);
    else if (a == "--view-angles") ok = value(&view_angles);
    else if (a == "--angles") ok = value(&angles);
    else if (a == "--budget") ok = value(&b) && (budget = std::atof(b.c_str())) > 0;
    else if (a == "--quick") quick = true;
    else if (a == "--foreshortened") foreshortened = true;
    else if (a == "--scene") ok = value(&scene_file);
    else if (a == "--budget-px") ok = value(&b) && (budget_px = std::atof(b.c_str())) > 0;
    else if (a == "--texel-density") ok = value(&b) && (texel_density = std::atof(b.c_str())) > 0;
    else if (a == "--tolerance-px") ok = value(&b) && (tolerance_px = std::atof(b.c_str())) > 0 && tolerance_px <= 4;
    else if (a == "--width") ok = value(&b) && (scene_width = std::atof(b.c_str())) >= 16 && scene_width <= 4096;
    else if (a == "--compare") compare = true;
    else if (a == "--exact-check") exact_check = true;
    else if (a == "--check-angles") ok = value(&check_angles);
    else if (a == "--azimuths") ok = value(&azimuths);
    else if (a == "--grid") ok = value(&b) && (grid = std::atof(b.c_str())) >= 1 && grid <= 1024;
    else if (a == "--depth") ok = value(&b) && (depth = std::atof(b.c_str())) > 0 && depth <= 10;
    else ok = false;
    if (!ok) {
      std::fputs(kUsage, stderr);
      return 2;
    }
  }
  for (const auto& d : stage_dirs) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) {
      std::fprintf(stderr, "relief-gpu-bench: --stages %s: not a folder\n", d.c_str());
      return 2;
    }
  }
  // The registry with the user's stage folders; a stage file with a problem is reported and left out.
  for (const auto& d : relief::Registry::reload(stage_dirs)) std::fprintf(stderr, "%s\n", relief::format(d).c_str());
  if (exact_check) {
    std::vector<double> an = number_list(check_angles), az = number_list(azimuths);
    if (maps_dir.empty() || out_dir.empty() || an.empty() || az.empty()) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    return run_exact_check(maps_dir, out_dir, an, az, int(grid), depth, tolerance_px, command);
  }
  if (!fit.empty() && !textures.empty() && !scene_file.empty()) {
    if (budget_px <= 0) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    relief::bench::FitOptions o = quick ? relief::bench::quick_fit_options() : relief::bench::FitOptions{};
    return run_scene_fit(fit, textures, scene_file, budget_px, int(scene_width), o, compare, out_dir, command);
  }
  if (!fit.empty() && !textures.empty()) {
    relief::bench::FitOptions o = quick ? relief::bench::quick_fit_options() : relief::bench::FitOptions{};
    o.budget = budget;
    if ((budget_px > 0) != (texel_density > 0)) {
      std::fprintf(stderr, "relief-gpu-bench: --budget-px and --texel-density go together\n");
      return 2;
    }
    o.budget_px = budget_px, o.texel_density = texel_density;
    if (std::sscanf(view_angles.c_str(), "%lf:%lf", &o.min_angle, &o.max_angle) != 2 || o.min_angle >= o.max_angle) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    return run_fit(fit, textures, o, out_file, single_out);
  }
  if (!time.empty() && !textures.empty() && !out_dir.empty()) {
    std::vector<std::string> list;
    std::stringstream ss(time);
    for (std::string m; std::getline(ss, m, ',');) list.push_back(m);
    std::vector<double> at;
    double lo, hi, step;
    if (angles.find(':') == std::string::npos) at = number_list(angles);
    else if (std::sscanf(angles.c_str(), "%lf:%lf:%lf", &lo, &hi, &step) == 3 && step > 0 && lo <= hi)
      for (double v = lo; v <= hi + 1e-9; v += step) at.push_back(v);
    if (std::any_of(at.begin(), at.end(), [](double v) { return !(v >= 0 && v <= 89.9); })) at.clear();
    if (at.empty()) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    return run_time(list, textures, at, quick, foreshortened, out_dir, command);
  }
  std::vector<int> sizes;
  std::stringstream ss(!bake_timing.empty() ? bake_timing : sizes_arg);
  for (std::string t; std::getline(ss, t, ',');) {
    char* end = nullptr;
    long n = std::strtol(t.c_str(), &end, 10);
    if (t.empty() || *end || n < 4 || n > 8192) {
      std::fputs(kUsage, stderr);
      return 2;
    }
    sizes.push_back(int(n));
  }
  if (!bake_timing.empty()) return run_bake_timing(sizes);
  if ((maps_dir.empty() && sizes.empty()) || out_dir.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  return run_sweep(maps_dir, sizes, out_dir, quick, command);
}
