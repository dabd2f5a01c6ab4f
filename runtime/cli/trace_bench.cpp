// relief trace and relief bench.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "bench/bench.hpp"
#include "cli/cli.hpp"
#include "core/ground_truth.hpp"
#include "core/paths.hpp"
#include "core/raw_image.hpp"
#include "core/registry.hpp"
#include "core/suggest.hpp"
#include "core/validate.hpp"
#include "gl/context.hpp"
#include "gl/renderer.hpp"
#include "io/image_io.hpp"

namespace relief::cli {

namespace fs = std::filesystem;

namespace {

const char* kTraceHelp = R"(Usage: relief trace --height IMAGE --depth S --method ID [--set NAME=VALUE ...]
                    --view-angle DEG --azimuth DEG --size N [--wrap repeat|clamp] -o hits.exr

Runs stage ID's generated GLSL (the code a material uses) for the N x N entry points
uv0 = ((i + 0.5) / N, (j + 0.5) / N) with one tangent-space view vector
V = (sin t cos p, sin t sin p, cos t) (t = view angle from the normal, p = azimuth from +u toward +v), and
writes a float EXR with channels u0 v0 vx vy vz u v d (hit uv and depth fraction d; OpenEXR sorts channels by
name, so look them up by name: the attribute relief:channel_order keeps this order). `--method exact` writes
the CPU ground truth (the first intersection with the bilinear height field) in the same layout. For a
stage, the error against the ground truth is printed too.

Options: --set NAME=VALUE sets a stage parameter (repeatable), e.g. --set max_steps=64.
Defaults: --depth 0.05, --view-angle 60, --azimuth 0, --size 256, --wrap repeat.
)";

}  // namespace

int cmd_trace(const std::vector<std::string>& argv) {
  Args a;
  std::string err;
  if (!parse_args(argv, {"--height", "--depth", "--method", "--set", "--view-angle", "--azimuth", "--size", "--wrap", "-o", "--output"},
                  &a, &err)) {
    std::fprintf(stderr, "relief trace: %s\n", err.c_str());
    return kUsage;
  }
  if (a.has("-h") || a.has("--help")) {
    std::fputs(kTraceHelp, stdout);
    return kOk;
  }
  auto height = a.get("--height"), method = a.get("--method");
  auto out = a.get("-o") ? a.get("-o") : a.get("--output");
  if (!a.flags.empty() || !a.positional.empty() || !height || !method || !out) {
    std::fprintf(stderr, "relief trace: needs --height IMAGE --method ID -o OUT.exr (relief trace --help)\n");
    return kUsage;
  }
  double depth = 0.05, angle = 60, azimuth = 0, size = 256;
  struct { const char* name; double* v; double lo, hi; } nums[] = {
      {"--depth", &depth, 0, 10}, {"--view-angle", &angle, 0, 90}, {"--azimuth", &azimuth, -360, 360}, {"--size", &size, 1, 4096}};
  for (auto& n : nums)
    if (auto v = a.get(n.name)) {
      if (!parse_number(*v, n.v) || *n.v < n.lo || *n.v > n.hi) {
        std::fprintf(stderr, "relief trace: %s %s: expected a number in [%g, %g]\n", n.name, v->c_str(), n.lo, n.hi);
        return kUsage;
      }
    }
  std::string wrap = a.get("--wrap").value_or("repeat");
  if (wrap != "repeat" && wrap != "clamp" && wrap != "mirror") {
    std::fprintf(stderr, "relief trace: --wrap %s: expected repeat, clamp or mirror\n", wrap.c_str());
    return kUsage;
  }
  int n = int(size);
  auto img = load_image(*height, &err);
  if (!img) {
    std::fprintf(stderr, "relief trace: %s\n", err.c_str());
    return kIoError;
  }
  // texture -> height -> stage; the stage's parameters from --set, checked by validation.
  Graph g;
  g.base_dir = fs::current_path();
  auto node = [&](int id, const std::string& type, std::map<std::string, Value> params) {
    Node nd;
    nd.id = id;
    nd.type = type;
    nd.params = std::move(params);
    g.nodes.push_back(nd);
  };
  node(1, "texture", {{"file", Value::tex(fs::absolute(*height).string())}, {"wrap", Value::e(wrap)}});
  node(2, "height", {});
  const Registry& reg = Registry::instance();
  bool exact = *method == "exact";
  if (!exact) {
    const NodeType* t = reg.find(*method);
    if (!t || t->family != Family::Parallax) {
      std::string list;
      std::vector<std::string> ids = {"exact"};
      for (const NodeType* nt : reg.of_family(Family::Parallax)) {
        list += " " + nt->id;
        ids.push_back(nt->id);
      }
      std::fprintf(stderr, "relief trace: --method %s%s: expected exact or one of:%s\n", method->c_str(),
                   did_you_mean(*method, ids).c_str(), list.c_str());
      return kUsage;
    }
    std::map<std::string, Value> params = {{"depth", Value::f(depth)}};
    auto it = a.options.find("--set");
    if (it != a.options.end())
      for (const auto& kv : it->second) {
        auto eq = kv.find('=');
        const ParamDesc* p = eq == std::string::npos ? nullptr : t->param(kv.substr(0, eq));
        double v = 0;
        if (!p) {
          std::vector<std::string> names;
          for (const auto& x : t->params) names.push_back(x.name);
          std::fprintf(stderr, "relief trace: --set %s: %s has no such parameter%s (relief methods)\n", kv.c_str(),
                       method->c_str(), did_you_mean(kv.substr(0, eq), names).c_str());
          return kUsage;
        }
        std::string val = kv.substr(eq + 1);
        if (p->kind == ParamKind::Enum) params[p->name] = Value::e(val);
        else if (p->kind == ParamKind::Bool) params[p->name] = Value::b(val == "true" || val == "1");
        else if (parse_number(val, &v) && p->kind == ParamKind::Int) params[p->name] = Value::i(int(v));
        else if (parse_number(val, &v) && p->kind == ParamKind::Float) params[p->name] = Value::f(v);
        else {
          std::fprintf(stderr, "relief trace: --set %s: expected a %s\n", kv.c_str(), std::string(to_string(p->kind)).c_str());
          return kUsage;
        }
      }
    node(3, *method, params);
    node(4, "output", {});
    node(5, "shade", {});
    g.links = {{{1, "tex"}, {2, "map"}}, {{2, "field"}, {3, "field"}}, {{5, "color"}, {4, "color"}}};
    Diagnostics ds = validate(g, "relief trace");
    bool bad = false;
    for (const auto& d : ds)
      if (d.severity == Diagnostic::Severity::Error) {
        std::fprintf(stderr, "%s\n", format(d).c_str());
        bad = true;
      }
    if (bad) return kUsage;
  } else {
    g.links = {{{1, "tex"}, {2, "map"}}};
  }
  double t = angle * M_PI / 180, p = azimuth * M_PI / 180;
  glm::dvec3 V(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
  HeightSampler hs = HeightSampler::from_graph(g, 2, &*img);
  Image result(n, n, 8);
  auto put = [&](int i, int j, double u, double v, double d) {
    double vals[8] = {(i + 0.5) / n, (j + 0.5) / n, V.x, V.y, V.z, u, v, d};
    for (int c = 0; c < 8; ++c) result.at(i, j, c) = float(vals[c]);
  };
  if (exact) {
    auto t0 = std::chrono::steady_clock::now();
    std::vector<ExactHit> truth = exact_grid(hs, n, V, depth);
    double exact_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const ExactHit& h = truth[size_t(j) * n + i];
        put(i, j, h.uv.x, h.uv.y, h.d);
      }
    std::printf("exact: %dx%d rays in %.0f ms\n", n, n, exact_ms);
  } else {
    auto ctx = gl::HeadlessContext::create(&err);
    if (!ctx) {
      std::fprintf(stderr, "relief trace: %s\n", err.c_str());
      return kNoGpuContext;
    }
    gl::Tracer tracer([](const fs::path& path, std::string* e) { return load_image(path, e); });
    if (!tracer.set_stage(g, 3, "relief trace", &err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return kShaderError;
    }
    bench::Measurement mm;
    if (!bench::measure(tracer, hs, n, V, depth, &mm, &err)) {
      std::fprintf(stderr, "relief trace: %s\n", err.c_str());
      return kShaderError;
    }
    const Image& hits = mm.hits;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) put(i, j, hits.at(i, j, 0), hits.at(i, j, 1), hits.at(i, j, 2));
    const bench::Metrics& m = mm.metrics;
    std::printf("%s vs exact (%dx%d rays, view %g deg, azimuth %g deg, depth %g) on %s:\n"
                "  hit error in texels: mean %.4f, p95 %.4f, p99 %.4f, max %.4f\n"
                "  hidden surface %.2f%%, no hit %.2f%%, non-finite %.2f%%, %.2f height fetches per pixel\n",
                method->c_str(), n, n, angle, azimuth, depth, ctx->renderer().c_str(), m.mean, m.p95, m.p99, m.max,
                100 * m.wrong_surface, 100 * m.no_hit, 100 * m.non_finite, m.fetches);
  }
  if (!save_exr(*out, result, {"u0", "v0", "vx", "vy", "vz", "u", "v", "d"}, &err)) {
    std::fprintf(stderr, "relief trace: %s\n", err.c_str());
    return kIoError;
  }
  std::printf("wrote %s\n", out->c_str());
  return kOk;
}

namespace {
const char* kBenchHelp = R"(Usage: relief bench [--quick] [--out DIR] [--write-raw DIR] [--plot DIR]

Sweeps every parallax stage x its main parameters x the shipped height maps (smooth, spikes, steps, noise,
npot) x view angles (0, 30, 60, 80, 85, 89) and writes DIR/results.csv, results.json, results.md (the table,
with the Pareto-optimal settings per angle band) and pareto.png (gnuplot). Error: hit uv against the exact
intersection, in texels, over a grid of entry points. Cost: frame time of the material's full shader on a
plane filling a 1920x1080 frame, as a ratio to a floor pass timed in the same run (timer queries on GPUs,
glFinish and a clock on llvmpipe).

  --quick          48x48 rays, a 320x180 frame, fewer settings: minutes on a 2-core CPU with llvmpipe
  --out DIR        where to write (default bench-results)
  --write-raw DIR  only write the height maps as raw floats for relief-gpu-bench, and stop
  --plot DIR       only (re)make DIR/pareto.png from DIR/results.csv
)";
}  // namespace

int cmd_bench(const std::vector<std::string>& argv) {
  Args a;
  std::string err;
  if (!parse_args(argv, {"--out", "--write-raw", "--plot"}, &a, &err)) {
    std::fprintf(stderr, "relief bench: %s\n", err.c_str());
    return kUsage;
  }
  if (a.has("-h") || a.has("--help")) {
    std::fputs(kBenchHelp, stdout);
    return kOk;
  }
  for (const auto& f : a.flags)
    if (f != "--quick") {
      std::fprintf(stderr, "relief bench: unknown option %s\n", f.c_str());
      return kUsage;
    }
  if (auto dir = a.get("--plot")) {
    if (!bench::plot(*dir, &err)) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kIoError;
    }
    std::printf("wrote %s\n", (fs::path(*dir) / "pareto.png").c_str());
    return kOk;
  }
  std::vector<bench::HeightMap> maps;
  for (const char* name : {"smooth", "spikes", "steps", "noise", "npot"}) {
    auto path = resource_dirs().assets / "textures" / (std::string(name) + "_height.png");
    auto img = load_image(path, &err);
    if (!img) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kIoError;
    }
    maps.push_back({name, *img});
  }
  if (auto raw = a.get("--write-raw")) {
    fs::create_directories(*raw);
    for (const auto& m : maps) {
      auto path = fs::path(*raw) / (m.name + ".raw");
      if (!save_raw(path, m.image, &err)) {
        std::fprintf(stderr, "relief bench: %s\n", err.c_str());
        return kIoError;
      }
      std::printf("wrote %s\n", path.c_str());
    }
    return kOk;
  }
  bool quick = a.has("--quick");
  std::string out = a.get("--out").value_or("bench-results");
  auto ctx = gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief bench: %s\n", err.c_str());
    return kNoGpuContext;
  }
  bench::Options opt = quick ? bench::quick_options() : bench::Options{};
  opt.software = ctx->is_software();
  std::vector<bench::Case> cases;
  auto t0 = std::chrono::steady_clock::now();
  if (!bench::run(opt, maps, bench::default_settings(quick), &cases, &err,
                  [](const std::string& l) { std::printf("%s\n", l.c_str()); std::fflush(stdout); })) {
    std::fprintf(stderr, "relief bench: %s\n", err.c_str());
    return kShaderError;
  }
  std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  std::string command = "relief bench";
  for (const auto& s : argv) command += " " + s;
  bench::Provenance p{command, ctx->renderer() + " / " + ctx->version(), date};
  if (!bench::write_results(out, cases, p, &err)) {
    std::fprintf(stderr, "relief bench: %s\n", err.c_str());
    return kIoError;
  }
  bool plotted = bench::plot(out, &err);
  if (!plotted) std::fprintf(stderr, "relief bench: %s\n", err.c_str());
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%zu cases in %.0f s on %s\nwrote %s/results.csv, results.json, results.md%s\n", cases.size(), s,
              p.device.c_str(), out.c_str(), plotted ? ", pareto.png" : "");
  for (const auto& sm : bench::summarize(cases))
    if (sm.pareto)
      std::printf("  Pareto %-10s %-44s cost %.2fx, p95 %.3f texels\n", sm.band.c_str(), sm.setting.label().c_str(), sm.cost, sm.p95);
  return plotted ? kOk : kIoError;
}

}  // namespace relief::cli
