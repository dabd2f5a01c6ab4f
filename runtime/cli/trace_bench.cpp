// relief trace and relief bench.
#include <chrono>
#include <functional>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "bench/bench.hpp"
#include "cli/cli.hpp"
#include "core/truth/ground_truth.hpp"
#include "core/util/paths.hpp"
#include "core/util/raw_image.hpp"
#include "core/model/registry.hpp"
#include "core/util/suggest.hpp"
#include "core/model/validate.hpp"
#include "core/model/graph_edit.hpp"
#include "gl/context.hpp"
#include "gl/renderer.hpp"
#include "io/image_io.hpp"
#include "io/scene_io.hpp"
#include "bench/scene_trace.hpp"
#include "bench/scene_fit.hpp"
#include "core/util/atomic_file.hpp"
#include <nlohmann/json.hpp>

namespace relief::cli {

namespace fs = std::filesystem;

namespace {

const char* kTraceHelp = R"(Usage: relief trace --height IMAGE --depth S --method ID [--set NAME=VALUE ...]
                    --view-angle DEG --azimuth DEG --size N [--wrap repeat|clamp|mirror] [--texel-density T] [-o hits.exr]
       relief trace --material M.json [--node ID] [--method exact] [--set NAME=VALUE ...]
                    --view-angle DEG --azimuth DEG --size N [--texel-density T] [-o hits.exr]
       relief trace --material M.json --scene S.gltf [--camera NAME|all] [--size WxH] [--method ID] [--set ...] [--time] [-o DIR]

Runs stage ID's generated GLSL (the code a material uses) for the N x N entry points
uv0 = ((i + 0.5) / N, (j + 0.5) / N) with one tangent-space view vector
V = (sin t cos p, sin t sin p, cos t) (t = view angle from the normal, p = azimuth from +u toward +v), and
prints its error against the ground truth (the first intersection with the bilinear height field): mean,
p95, p99 and max hit error in texels of the height texture as the field samples it, and in screen pixels
for a plane at --texel-density T texels per pixel seen head-on (default 1, the bench's frame: the uv error
through the inverse of the pixel's uv footprint, foreshortened by the view angle; every ray stands for such a
pixel, whose footprint a dispatch's footprint branches and pyramidal's tolerance_px read, while the fetches stay at
level 0; with --texel-density given, a miss counts only where it is over a texel and over a pixel, as on a scene); the rays that missed
their first surface (more than a texel beyond it, past a rise of the field), as "hidden surface" or, ending
within 2^-12 of the floor, "no hit"; those that stopped more than a texel short of it ("stopped early": for an exact
stage, a near miss within float's resolution taken as a contact, docs/CONVENTIONS.md section 8); non-finite
results, height fetches per pixel, and the ray with the largest error. With -o it writes a float EXR with channels
u0 v0 vx vy vz u v d (hit uv and depth fraction d; OpenEXR sorts channels by name, so look them up by name:
the attribute relief:channel_order keeps this order). `--method exact` writes the CPU ground truth.

--material traces the material's displacement exactly as generated: its parallax node (a stage or a
dispatch), its height node (channel, invert, scale/bias, tiling, offset), the texture's wrap, its depth and
reference plane. The entry points are in the stage's uv (a texcoord node's tiling in front of it is left
out: the trace covers one unit square of the stage's uv). --node picks the stage when there are several.

On a scene (--scene S.gltf [--camera NAME|all] [--size WxH] [-o DIR]), every pixel the scene's meshes cover is
one ray: its own entry uv (the mesh's, through a texcoord node's tiling in front of the stage), its tangent-space
view vector and its uv derivatives (what the stage's fetches use, as the render's do), traced by the stage and by
the ground truth. The hit error is reported in screen pixels, |J^-1 (uv - uv_exact)| with J = [dFdx(uv) dFdy(uv)]
the pixel's own uv Jacobian, and in texels, over the covered pixels: mean, p95, p99 and max, with the hidden-surface,
no-hit, stopped-early and non-finite counts and the worst pixel. Pixels seen from behind their shading normal
(V.z <= 0: a smooth mesh's silhouette, where no height field is seen from above) are counted and left out, and so
are pixels whose uv does not move across them (a uv Jacobian of determinant 0). -o DIR writes DIR/scene_trace.json and an error
image per camera, DIR/trace_<camera>.png (error in pixels on a log scale: 0.01 or less dark blue, 1 yellow-green,
10 or more red; hidden surface magenta, no hit cyan, non-finite white; seen from behind mid grey, uncovered dark grey).
For a dispatch it also prints each branch's share of the covered pixels and writes DIR/branches_<camera>.png, a
colour per branch in the branches' order (orange, sky blue, green, yellow, blue, vermilion, pink, grey). Default --size: 640
wide with the camera's aspect (4:3 when it has none); the first camera by default, the framing camera when the
scene has none. --time also renders the material (the stage as traced, with its own options) through each camera
and reports its frame time against a floor pass timed in the same run. docs/SCENES.md, "Error in pixels".

Options: --set NAME=VALUE sets a stage parameter (repeatable), e.g. --set max_steps=64.
Defaults: --depth 0.05, --view-angle 60, --azimuth 30 (relief bench's), --size 256, --wrap repeat, --texel-density 1.
)";

// --set NAME=VALUE for stage type t, into params; false (and a message) for a bad one.
bool read_sets(const Args& a, const NodeType& t, std::map<std::string, Value>* params) {
  auto it = a.options.find("--set");
  if (it == a.options.end()) return true;
  for (const auto& kv : it->second) {
    auto eq = kv.find('=');
    const ParamDesc* p = eq == std::string::npos ? nullptr : t.param(kv.substr(0, eq));
    double v = 0;
    if (!p) {
      std::vector<std::string> names;
      for (const auto& x : t.params) names.push_back(x.name);
      std::fprintf(stderr, "relief trace: --set %s: %s has no such parameter%s (relief methods)\n", kv.c_str(),
                   t.id.c_str(), did_you_mean(kv.substr(0, eq), names).c_str());
      return false;
    }
    std::string val = kv.substr(eq + 1);
    if (p->kind == ParamKind::Enum) (*params)[p->name] = Value::e(val);
    else if (p->kind == ParamKind::Bool) (*params)[p->name] = Value::b(val == "true" || val == "1");
    else if (parse_number(val, &v) && p->kind == ParamKind::Int && v == std::floor(v) && std::fabs(v) <= 1e9)
      (*params)[p->name] = Value::i(int(v));
    else if (parse_number(val, &v) && p->kind == ParamKind::Float) (*params)[p->name] = Value::f(v);
    else {
      // An int given 7.9 is refused, never truncated to 7.
      std::fprintf(stderr, "relief trace: --set %s: %s is %s: expected %s\n", kv.c_str(), p->name.c_str(),
                   p->kind == ParamKind::Int ? "an int" : "a float", p->kind == ParamKind::Int ? "a whole number" : "a number");
      return false;
    }
  }
  return true;
}

bool print_errors(const Diagnostics& ds) {
  bool bad = false;
  for (const auto& d : ds)
    if (d.severity == Diagnostic::Severity::Error) {
      std::fprintf(stderr, "%s\n", format(d).c_str());
      bad = true;
    }
  return bad;
}

}  // namespace

namespace {

// --method: a single parallax stage (or exact); the list of them in the message otherwise.
int trace_method(const std::string& method, const NodeType** t) {
  const Registry& reg = Registry::instance();
  *t = reg.find(method);
  if (!*t || (*t)->family != Family::Parallax || (*t)->has_branches) {
    std::string list;
    std::vector<std::string> ids = {"exact"};
    for (const NodeType* nt : reg.of_family(Family::Parallax)) {
      if (nt->has_branches) continue;
      list += " " + nt->id;
      ids.push_back(nt->id);
    }
    std::fprintf(stderr, "relief trace: --method %s%s: expected exact or one of:%s\n", method.c_str(),
                 did_you_mean(method, ids).c_str(), list.c_str());
    return kUsage;
  }
  return kOk;
}

// The probe of a material's stage (--material), its method swapped by --method and its parameters set by --set.
// `full`: the material itself with the same stage (what --time renders).
int material_probe(const Args& a, const std::string& material, double node_id, const NodeType* t, bool exact,
                   bench::MaterialStage* out, std::string* label, Graph* full) {
  const Registry& reg = Registry::instance();
  std::string err;
  bench::MaterialStage& ms = *out;
  Graph g;
  if (int rc = load_graph(material, &g, label)) return rc;
  if (!bench::find_material_stage(g, int(node_id), &ms, &err)) {
    std::fprintf(stderr, "%s: %s\n", material.c_str(), err.c_str());
    return kUsage;  // a valid material the command cannot apply to as asked (vertex displacement, --node)
  }
  Node* st = ms.graph.find(ms.stage);
  if (t && st->type != t->id) swap_node_type(ms.graph, ms.stage, t->id);
  if (!exact && !read_sets(a, *reg.find(st->type), &st->params)) return kUsage;
  // --set may change the surface's depth or reference plane: the ground truth follows.
  ms.read_surface();
  *full = g;
  if (Node* fn = full->find(ms.stage)) {
    *fn = *st;
    drop_links_into_missing_inputs(*full, ms.stage);
  }
  return kOk;
}

// The probe of --height IMAGE: texture -> height -> the --method stage (its parameters from --set).
int height_probe(const Args& a, const std::string& height, const std::string& method, const NodeType* t, bool exact,
                 double depth, const std::string& wrap, bench::MaterialStage* out) {
  bench::MaterialStage& ms = *out;
  // texture -> height -> stage; the stage's parameters from --set, checked by validation.
  Graph& g = ms.graph;
  g.base_dir = fs::current_path();
  auto node = [&](int id, const std::string& type, std::map<std::string, Value> params) {
    Node nd;
    nd.id = id;
    nd.type = type;
    nd.params = std::move(params);
    g.nodes.push_back(nd);
  };
  node(1, "texture", {{"file", Value::tex(fs::absolute(height).string())}, {"wrap", Value::e(wrap)}});
  node(2, "height", {});
  g.links = {{{1, "tex"}, {2, "map"}}};
  ms.height_node = 2;
  ms.texture_node = 1;
  ms.texture = fs::absolute(height).string();
  ms.depth = depth;
  if (!exact) {
    std::map<std::string, Value> params = {{"depth", Value::f(depth)}};
    if (!read_sets(a, *t, &params)) return kUsage;
    node(3, method, params);
    node(4, "output", {});
    node(5, "shade", {});
    g.links.push_back({{2, "field"}, {3, "field"}});
    g.links.push_back({{5, "color"}, {4, "color"}});
    ms.stage = 3;
    ms.read_surface();  // --set depth or reference_plane moves the ground truth too
  }
  return kOk;
}

// The stage traced on the GPU against the exact ground truth, its hits into `put`, the metrics printed.
int trace_stage(const bench::MaterialStage& ms, const HeightSampler& hs, int n, glm::dvec3 V, const std::string& label,
                const std::string& stage_type, double angle, double azimuth,
                const std::function<void(int, int, double, double, double)>& put) {
  std::string err;
  double depth = ms.depth;
  auto ctx = gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief trace: %s\n", err.c_str());
    return kNoGpuContext;
  }
  gl::Tracer tracer([](const fs::path& path, std::string* e) { return load_image(path, e); });
  if (!tracer.set_stage(ms.graph, ms.stage, label, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return kShaderError;
  }
  bench::Measurement mm;
  if (!bench::measure(tracer, ms, hs, n, V, &mm, &err)) {
    std::fprintf(stderr, "relief trace: %s\n", err.c_str());
    return kShaderError;
  }
  const Image& hits = mm.hits;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) put(i, j, hits.at(i, j, 0), hits.at(i, j, 1), hits.at(i, j, 2));
  const bench::Metrics& m = mm.metrics;
  std::printf("%s vs exact (%dx%d rays, view %g deg, azimuth %g deg, depth %g) on %s:\n"
              "  hit error in texels: mean %.4f, p95 %.4f, p99 %.4f, max %.4f\n"
              "  hit error in pixels (a plane at %g texels per pixel): mean %.4f, p95 %.4f, p99 %.4f, max %.4f\n"
              "  hidden surface %.2f%%, no hit %.2f%%, stopped early %.3f%%, non-finite %.2f%%, %.2f height fetches per pixel\n",
              stage_type.c_str(), n, n, angle, azimuth, depth, ctx->renderer().c_str(), m.mean, m.p95, m.p99, m.max,
              ms.texel_density, m.mean_px, m.p95_px, m.p99_px, m.max_px, 100 * m.wrong_surface, 100 * m.no_hit, 100 * m.early, 100 * m.non_finite, m.fetches);
  // The ray with the largest error, so that a miss can be traced again alone.
  size_t worst = 0;
  for (size_t k = 1; k < mm.error.size(); ++k)
    if (mm.error[k] > mm.error[worst]) worst = k;
  if (!mm.error.empty() && mm.error[worst] > 0) {
    int wi = int(worst % n), wj = int(worst / n);
    const ExactHit& e = mm.exact[worst];
    std::printf("  worst ray: entry (%d, %d) uv0 (%.6f, %.6f): stage uv (%.6f, %.6f) d %.6f, exact uv (%.6f, %.6f) d %.6f\n",
                wi, wj, (wi + 0.5) / n, (wj + 0.5) / n, hits.at(wi, wj, 0), hits.at(wi, wj, 1), hits.at(wi, wj, 2),
                e.uv.x, e.uv.y, e.d);
  }
  return kOk;
}

// --scene: the stage traced for every covered pixel of each camera, its error in screen pixels.
int trace_on_scene(const Args& a, const bench::MaterialStage& ms, const HeightSampler& hs, const std::string& label,
                   const std::string& stage_type, const Graph& full_material) {
  std::string err;
  if (!ms.uv_problem.empty()) {
    std::fprintf(stderr, "relief trace: %s: %s\n", label.c_str(), ms.uv_problem.c_str());
    return kUsage;
  }
  int w = 640, h = 0;  // h 0: from the camera's aspect
  if (!read_size(a, "trace", 4096, &w, &h)) return kUsage;
  Scene scene;
  if (!load_scene(*a.get("--scene"), &scene, &err)) {
    std::fprintf(stderr, "relief trace: %s\n", err.c_str());
    return kIoError;
  }
  for (const auto& warning : scene.warnings) std::fprintf(stderr, "relief trace: %s: %s\n", scene.file.c_str(), warning.c_str());
  std::vector<SceneCamera> cams;
  if (!pick_cameras(scene, a.get("--camera").value_or(""), "trace", &cams)) return kUsage;
  auto ctx = gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief trace: %s\n", err.c_str());
    return kNoGpuContext;
  }
  gl::Tracer tracer([](const fs::path& path, std::string* e) { return load_image(path, e); });
  if (!tracer.set_stage(ms.graph, ms.stage, label, &err, true, true)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return kShaderError;
  }
  auto dir = a.get("-o") ? a.get("-o") : a.get("--output");
  if (dir) {
    std::error_code ec;
    fs::create_directories(*dir, ec);
  }
  const glm::vec2 ts = hs.texel_size();
  const bench::UvTransform uv{glm::vec2(ms.uv_scale), glm::vec2(ms.uv_offset)};
  nlohmann::json j = {{"material", label}, {"scene", scene.file}, {"stage", stage_type}, {"depth", ms.depth}, {"renderer", ctx->renderer()}};
  // --time: the material as a whole (the stage as traced, with its options), rendered through each camera.
  std::unique_ptr<gl::Renderer> timer;
  Graph timed_material = full_material;
  if (a.has("--time")) timer = std::make_unique<gl::Renderer>([](const fs::path& path, std::string* e) { return load_image(path, e); });
  for (const auto& c : cams) {
    int ch = h > 0 ? h : std::max(1, int(std::lround(w / c.aspect.value_or(4.0f / 3.0f))));
    bench::ScenePixels px;
    bench::SceneTrace t;
    nlohmann::json cj_extra = nlohmann::json::object();
    auto t0 = std::chrono::steady_clock::now();
    if (!bench::scene_pixels(scene, c, w, ch, glm::vec2(1.0f / ts.x, 1.0f / ts.y), &px, &err, uv) ||
        !bench::trace_scene(tracer, ms, hs, px, &t, &err)) {
      std::fprintf(stderr, "relief trace: camera \"%s\": %s\n", c.name.c_str(), err.c_str());
      return kShaderError;
    }
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bench::Metrics& m = t.metrics;
    std::printf("%s vs exact on camera \"%s\" (%dx%d, %ld covered pixels, depth %g) on %s, %.1f s:\n"
                "  hit error in pixels: mean %.4f, p95 %.4f, p99 %.4f, max %.4f\n"
                "  hit error in texels: mean %.4f, p95 %.4f, p99 %.4f, max %.4f\n"
                "  hidden surface %ld px (%.3f%%), no hit %ld px (%.3f%%), stopped early %ld px (%.3f%%), non-finite %ld px (%.3f%%), "
                "%.2f height fetches per pixel\n",
                stage_type.c_str(), c.name.c_str(), w, ch, t.covered, ms.depth, ctx->renderer().c_str(), secs, m.mean_px, m.p95_px,
                m.p99_px, m.max_px, m.mean, m.p95, m.p99, m.max, t.hidden, 100 * m.wrong_surface, t.no_hit, 100 * m.no_hit, t.early,
                100 * m.early, t.non_finite, 100 * m.non_finite, m.fetches);
    if (t.behind > 0)
      std::printf("  %ld px seen from behind their shading normal (a smooth mesh's silhouette): not measured\n", t.behind);
    if (t.flat > 0) std::printf("  %ld px whose uv does not move across them (no uv footprint): not measured\n", t.flat);
    // A dispatch: which branch each pixel takes (the generated test's rule: the first branch whose footprint and view
    // angle conditions hold), as shares and an image.
    std::vector<double> branch_shares;
    Image branch_img;
    if (const Node* sn = ms.graph.find(ms.stage); sn && !sn->branches.empty()) {
      bench::branch_map(sn->branches, px, &branch_img, &branch_shares);
      nlohmann::json shares = nlohmann::json::array();
      std::printf("  branches:");
      for (size_t b = 0; b < branch_shares.size(); ++b) {
        std::string name = bench::Setting{sn->branches[b].method, sn->branches[b].params}.label();
        std::printf("%s %s %.1f%%", b ? "," : "", name.c_str(), 100 * branch_shares[b]);
        shares.push_back({{"method", name}, {"share", branch_shares[b]}});
      }
      std::printf(" of the covered pixels\n");
      cj_extra["branches"] = shares;
    }
    if (timer) {
      // The whole material's render of the scene through this camera, against a floor pass in the same run.
      double floor_ms = 0, ms_frame = 0;
      bool soft = ctx->is_software();
      int warmup = soft ? 3 : 10, frames = soft ? 9 : 50;
      if (!bench::time_scene_render(*timer, bench::floor_graph(), "floor", scene, c, w, ch, warmup, frames, soft, &floor_ms, &err) ||
          !bench::time_scene_render(*timer, timed_material, label, scene, c, w, ch, warmup, frames, soft, &ms_frame, &err)) {
        std::fprintf(stderr, "relief trace: timing camera \"%s\": %s\n", c.name.c_str(), err.c_str());
        return kShaderError;
      }
      std::printf("  frame time %.3f ms, %.2fx a floor pass (%.3f ms) in the same run\n", ms_frame, ms_frame / floor_ms, floor_ms);
      cj_extra["frame_ms"] = ms_frame;
      cj_extra["floor_ms"] = floor_ms;
      cj_extra["cost"] = ms_frame / floor_ms;
    }
    nlohmann::json cj = {{"camera", c.name},       {"width", w},           {"height", ch},          {"covered", t.covered},
                         {"behind", t.behind},     {"flat", t.flat},   {"hidden_surface_px", t.hidden}, {"no_hit_px", t.no_hit},
                         {"mean_px", m.mean_px},   {"p95_px", m.p95_px},   {"p99_px", m.p99_px},    {"max_px", m.max_px},
                         {"mean", m.mean},         {"p95", m.p95},         {"p99", m.p99},          {"max", m.max},
                         {"hidden_surface", m.wrong_surface}, {"no_hit", m.no_hit}, {"early", m.early},
                         {"non_finite", m.non_finite}, {"fetches", m.fetches}};
    if (t.worst >= 0) {
      size_t i = size_t(t.worst);
      int x = int(i % w), y = int(i / w);
      const bench::PixelRay& r = px.rays[i];
      const ExactHit& e = t.exact[i];
      std::printf("  worst pixel: (%d, %d) from the bottom left, entry uv (%.6f, %.6f), view angle %.2f deg: stage uv (%.6f, %.6f) "
                  "d %.6f, exact uv (%.6f, %.6f) d %.6f, %.3f px, %.3f texels\n",
                  x, y, r.uv.x, r.uv.y, px.angle_deg[i], t.hits.at(x, y, 0), t.hits.at(x, y, 1), t.hits.at(x, y, 2), e.uv.x, e.uv.y,
                  e.d, t.error_px[i], t.error_texels[i]);
      cj["worst"] = {{"x", x}, {"y", y}, {"uv0", {r.uv.x, r.uv.y}}, {"view_ts", {r.view.x, r.view.y, r.view.z}},
                     {"stage_uv", {t.hits.at(x, y, 0), t.hits.at(x, y, 1)}}, {"exact_uv", {e.uv.x, e.uv.y}},
                     {"error_px", t.error_px[i]}, {"error_texels", t.error_texels[i]}};
    }
    if (dir) {
      // One file per camera, its name kept to safe characters.
      std::string stem;
      for (char ch2 : c.name) stem += std::isalnum(static_cast<unsigned char>(ch2)) || ch2 == '-' || ch2 == '_' ? ch2 : '_';
      fs::path png = fs::path(*dir) / ("trace_" + (stem.empty() ? std::string("camera") : stem) + ".png");
      const Image img = bench::error_image(t);  // rows in GL order, as save_png takes them
      if (!save_png(png, img, &err)) {
        std::fprintf(stderr, "relief trace: %s\n", err.c_str());
        return kIoError;
      }
      cj["image"] = png.filename().string();
      std::printf("  wrote %s\n", png.c_str());
      if (!branch_shares.empty()) {
        fs::path bpng = fs::path(*dir) / ("branches_" + (stem.empty() ? std::string("camera") : stem) + ".png");
        if (!save_png(bpng, branch_img, &err)) {
          std::fprintf(stderr, "relief trace: %s\n", err.c_str());
          return kIoError;
        }
        cj["branch_image"] = bpng.filename().string();
        std::printf("  wrote %s\n", bpng.c_str());
      }
    }
    for (auto it = cj_extra.begin(); it != cj_extra.end(); ++it) cj[it.key()] = it.value();
    j["cameras"].push_back(cj);
  }
  if (dir) {
    if (!write_file_atomic(fs::path(*dir) / "scene_trace.json", j.dump(1) + "\n", &err)) {
      std::fprintf(stderr, "relief trace: %s\n", err.c_str());
      return kIoError;
    }
    std::printf("wrote %s/scene_trace.json\n", dir->c_str());
  }
  return kOk;
}

}  // namespace

int cmd_trace(const Args& a, const std::vector<std::string>&) {
  std::string err;
  auto height = a.get("--height"), material = a.get("--material"), method = a.get("--method");
  auto out = a.get("-o") ? a.get("-o") : a.get("--output");
  if (!a.positional.empty() || (height.has_value() == material.has_value()) ||
      (height && !method)) {
    std::fprintf(stderr, "relief trace: needs --height IMAGE --method ID, or --material M.json (relief trace --help)\n");
    return kUsage;
  }
  const bool on_scene = a.get("--scene").has_value();
  if (on_scene) {
    for (const char* o : {"--view-angle", "--azimuth", "--texel-density"})
      if (a.get(o)) {
        std::fprintf(stderr, "relief trace: %s: with --scene every pixel's ray comes from the scene's camera\n", o);
        return kUsage;
      }
    if (a.has("--time") && !material) {
      std::fprintf(stderr, "relief trace: --time renders a material: give --material M.json\n");
      return kUsage;
    }
    if (method && *method == "exact") {
      std::fprintf(stderr, "relief trace: --method exact: on a scene the ground truth is what each stage is measured against; "
                           "pick a stage\n");
      return kUsage;
    }
  } else if (a.get("--camera") || a.has("--time")) {
    std::fprintf(stderr, "relief trace: %s: needs --scene S.gltf\n", a.get("--camera") ? "--camera" : "--time");
    return kUsage;
  }
  if (material)
    for (const char* o : {"--depth", "--wrap"})
      if (a.get(o)) {
        std::fprintf(stderr, "relief trace: %s: the material sets it (its stage's depth, its texture's wrap)\n", o);
        return kUsage;
      }
  double depth = 0.05, angle = 60, azimuth = bench::kDefaultAzimuth, size = 256, node_id = -1, density = 1;
  if (!read_numbers(a, "trace", {{"--depth", &depth, 0, 10}, {"--view-angle", &angle, 0, 90}, {"--azimuth", &azimuth, -360, 360},
                                  {"--node", &node_id, 1, 1e9}, {"--texel-density", &density, 1e-3, 1e3}}) ||
      (!on_scene && !read_numbers(a, "trace", {{"--size", &size, 1, 4096}})))  // a scene's --size is WxH
    return kUsage;
  std::string wrap = a.get("--wrap").value_or("repeat");
  if (wrap != "repeat" && wrap != "clamp" && wrap != "mirror") {
    std::fprintf(stderr, "relief trace: --wrap %s: expected repeat, clamp or mirror\n", wrap.c_str());
    return kUsage;
  }
  int n = int(size);
  bool exact = method && *method == "exact";
  const NodeType* t = nullptr;
  if (method && !exact)
    if (int rc = trace_method(*method, &t)) return rc;
  bench::MaterialStage ms;
  std::string label = "relief trace";
  Graph full_material;
  if (material) {
    if (int rc = material_probe(a, *material, node_id, t, exact, &ms, &label, &full_material)) return rc;
  } else {
    if (int rc = height_probe(a, *height, method.value_or(""), t, exact, depth, wrap, &ms)) return rc;
  }
  depth = ms.depth;
  ms.texel_density = density;
  ms.misses_in_pixels = a.get("--texel-density").has_value();  // judged in pixels when the pixels are named
  std::string stage_type = exact ? "exact" : ms.graph.find(ms.stage)->type;
  if (!exact && print_errors(validate(ms.graph, label))) return material ? kInvalidMaterial : kUsage;
  auto img = load_image(ms.graph.resolve(ms.texture), &err);
  if (!img) {
    std::fprintf(stderr, "relief trace: %s\n", err.c_str());
    return kIoError;
  }
  HeightSampler hs = ms.sampler(*img);
  if (on_scene) return trace_on_scene(a, ms, hs, label, stage_type, full_material);
  glm::dvec3 V = view_vector(angle, azimuth);
  Image result(n, n, 8);
  auto put = [&](int i, int j, double u, double v, double d) {
    double vals[8] = {(i + 0.5) / n, (j + 0.5) / n, V.x, V.y, V.z, u, v, d};
    for (int c = 0; c < 8; ++c) result.at(i, j, c) = float(vals[c]);
  };
  if (exact) {
    auto t0 = std::chrono::steady_clock::now();
    std::vector<ExactHit> truth = bench::exact_for(ms, hs, n, V);
    double exact_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const ExactHit& h = truth[size_t(j) * n + i];
        put(i, j, h.uv.x, h.uv.y, h.d);
      }
    std::printf("exact: %dx%d rays in %.0f ms\n", n, n, exact_ms);
  } else {
    if (int rc = trace_stage(ms, hs, n, V, label, stage_type, angle, azimuth, put)) return rc;
  }
  if (out) {
    if (!save_exr(*out, result, {"u0", "v0", "vx", "vy", "vz", "u", "v", "d"}, &err)) {
      std::fprintf(stderr, "relief trace: %s\n", err.c_str());
      return kIoError;
    }
    std::printf("wrote %s\n", out->c_str());
  }
  return kOk;
}

namespace {
const char* kBenchHelp = R"(Usage: relief bench [--quick] [--material M.json [--node ID] | --height IMAGE [--depth D] | --sizes N,N...]
                    [--out DIR] [--write-raw DIR] [--plot DIR]

Sweeps every parallax stage x its main parameters x height maps x view angles (0, 30, 60, 80, 85, 89) and
writes DIR/results.csv, results.json, results.md (the table, with the Pareto-optimal settings per angle
band) and pareto.png (gnuplot). Error: hit uv against the exact intersection, in texels, over a grid of
entry points. Cost: frame time of the full shader on a plane filling a 1920x1080 frame, as a ratio to a
floor pass timed in the same run (timer queries on GPUs, glFinish and a clock on llvmpipe). Each case
prints a line with its place in the sweep and the time left.

  --material M     sweep that material's height field (its height node's channel, invert, scale/bias,
                   tiling and offset, its texture's wrap, its stage's depth and reference plane) instead
                   of the shipped maps (smooth, spikes, steps, noise, npot, texels, walls)
  --height IMAGE   sweep this height map (red channel as is, repeat wrap) at --depth D (default 0.05)
  --sizes N,N...   the map-size sweep: generated maps of N x N texels (the same relief at every size, with
                   spikes down to one texel wide), POM 32 and 64 and every exact stage, at 30, 60, 80 and
                   89 deg; also writes DIR/sizes.md and sizes.png (cost against map size)
  --quick          48x48 rays, a 320x180 frame, fewer settings and maps: about a minute on a 2-core CPU
  --out DIR        where to write (default bench-results)
  --write-raw DIR  only write the height maps (with --material: every texture it uses) as raw floats for
                   relief-gpu-bench, and stop
  --plot DIR       only (re)make DIR/pareto.png from DIR/results.csv
  --exact-check    instead of the sweep, the watertight check of the exact stages (those that trace a bake):
                   each traced on the maps at 0, 30, 45, 60, 70, 75, 79.5, 80, 85 and 89 deg and azimuths 0,
                   30, 45, 60 and 75 (--quick: 60, 80, 89 and 30, 75), 128x128 rays on a GPU (48x48 on a CPU,
                   32x32 with --quick); writes DIR/check.csv and check.md: rays on hidden surfaces, with no hit
                   and stopped early, per stage (docs/CONVENTIONS.md, section 8); exits 7 if a ray missed its first
                   surface or a stage could not run. --check-angles A,A..., --azimuths A,A... and --grid N set the
                   views and the rays per side
)";
}  // namespace

namespace {

// The height maps the sweep runs on: a material's height field (--material), one image (--height), the generated
// size-sweep maps (--sizes), or the bench's own maps. A material's other textures go to `extra_textures` (for
// --write-raw).
int bench_maps(const Args& a, const std::optional<std::string>& material, const std::optional<std::string>& height,
               const std::vector<int>& sizes, bool quick, std::vector<bench::HeightMap>* out, double* depth_out,
               std::vector<std::pair<std::string, fs::path>>* extra_out) {
  std::string err;
  double& depth = *depth_out;
  std::vector<bench::HeightMap>& maps = *out;
  auto& extra_textures = *extra_out;
  if (material) {
    Graph g;
    std::string label;
    if (int rc = load_graph(*material, &g, &label)) return rc;
    double node = -1;
    if (auto v = a.get("--node"); v && (!parse_number(*v, &node) || node < 1)) {
      std::fprintf(stderr, "relief bench: --node %s: expected a node id\n", v->c_str());
      return kUsage;
    }
    bench::MaterialStage ms;
    if (!bench::find_material_stage(g, int(node), &ms, &err)) {
      std::fprintf(stderr, "%s: %s\n", material->c_str(), err.c_str());
      return kUsage;  // a valid material the command cannot apply to as asked (vertex displacement, --node)
    }
    auto img = load_image(g.resolve(ms.texture), &err);
    if (!img) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kIoError;
    }
    bench::HeightMap hm;
    hm.name = fs::path(*material).stem().string();
    hm.image = std::move(*img);
    hm.height_params = g.find(ms.height_node)->params;
    if (const Value* w = g.param(*g.find(ms.texture_node), "wrap")) hm.wrap = w->str;
    hm.reference = ms.reference;
    maps.push_back(std::move(hm));
    depth = ms.depth;
    for (const Node& n : g.nodes)
      if (const Value* f = g.param(n, "file"); f && f->kind == ParamKind::Texture && !f->str.empty())
        extra_textures.push_back({fs::path(f->str).stem().string(), g.resolve(f->str)});
  } else if (height) {
    if (auto v = a.get("--depth"); v && (!parse_number(*v, &depth) || depth < 0 || depth > 10)) {
      std::fprintf(stderr, "relief bench: --depth %s: expected a number in [0, 10]\n", v->c_str());
      return kUsage;
    }
    auto img = load_image(*height, &err);
    if (!img) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kIoError;
    }
    maps.push_back({fs::path(*height).stem().string(), std::move(*img)});
  } else if (!sizes.empty()) {
    for (int n : sizes) maps.push_back({"size" + std::to_string(n), bench::sweep_map(n)});
  } else {
    // The quick sweep keeps the maps that differ most (smooth, thin spikes, sharp steps).
    std::vector<const char*> names = {"smooth", "spikes", "steps", "noise", "npot", "texels", "walls"};
    if (quick && !a.get("--write-raw")) names = {"smooth", "spikes", "steps"};
    for (const char* name : names) {
      auto path = resource_dirs().assets / "textures" / (std::string(name) + "_height.png");
      auto img = load_image(path, &err);
      if (!img) {
        std::fprintf(stderr, "relief bench: %s\n", err.c_str());
        return kIoError;
      }
      maps.push_back({name, *img});
    }
  }
  return kOk;
}

// --write-raw DIR: the maps (or a material's textures) as raw files for relief-gpu-bench.
int write_raw_maps(const fs::path& raw, const std::vector<bench::HeightMap>& maps,
                   const std::vector<std::pair<std::string, fs::path>>& extra_textures) {
  std::string err;
  fs::create_directories(raw);
  for (const auto& [stem, file] : extra_textures) {
    auto img = load_image(file, &err);
    auto path = raw / (stem + ".raw");
    if (!img || !save_raw(path, *img, &err)) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kIoError;
    }
    std::printf("wrote %s\n", path.c_str());
  }
  if (!extra_textures.empty()) return kOk;
  for (const auto& m : maps) {
    auto path = raw / (m.name + ".raw");
    if (!save_raw(path, m.image, &err)) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kIoError;
    }
    std::printf("wrote %s\n", path.c_str());
  }
  return kOk;
}

}  // namespace

namespace {
// What a bench result records of its run: the command line, the device and the date.
bench::Provenance provenance(const std::vector<std::string>& argv, const gl::HeadlessContext& ctx) {
  std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  std::string command = "relief bench";
  for (const auto& s : argv) command += " " + s;
  return {command, ctx.renderer() + " / " + ctx.version(), date};
}
}  // namespace

int cmd_bench(const Args& a, const std::vector<std::string>& argv) {
  std::string err;
  if (auto dir = a.get("--plot")) {
    if (!bench::plot(*dir, &err)) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kIoError;
    }
    std::printf("wrote %s\n", (fs::path(*dir) / "pareto.png").c_str());
    if (bench::plot_sizes(*dir, &err)) std::printf("wrote %s, sizes.md\n", (fs::path(*dir) / "sizes.png").c_str());
    return kOk;
  }
  auto material = a.get("--material"), height = a.get("--height"), sizes_arg = a.get("--sizes");
  if (int(bool(material)) + int(bool(height)) + int(bool(sizes_arg)) > 1) {
    std::fprintf(stderr, "relief bench: --material, --height and --sizes: pick one\n");
    return kUsage;
  }
  std::vector<int> sizes;
  if (sizes_arg) {
    std::stringstream ss(*sizes_arg);
    for (std::string t; std::getline(ss, t, ',');) {
      double n = 0;
      if (!parse_number(t, &n) || n < 4 || n > 8192 || n != std::floor(n)) {
        std::fprintf(stderr, "relief bench: --sizes %s: expected a comma-separated list of sizes in [4, 8192]\n", sizes_arg->c_str());
        return kUsage;
      }
      sizes.push_back(int(n));
    }
  }
  if (a.get("--depth") && !height) {
    std::fprintf(stderr, "relief bench: --depth goes with --height (a material sets its own depth)\n");
    return kUsage;
  }
  if (a.get("--node") && !material) {
    std::fprintf(stderr, "relief bench: --node goes with --material\n");
    return kUsage;
  }
  bool quick = a.has("--quick");
  double depth = 0.05;
  std::vector<bench::HeightMap> maps;
  std::vector<std::pair<std::string, fs::path>> extra_textures;  // --write-raw with --material
  if (int rc = bench_maps(a, material, height, sizes, quick, &maps, &depth, &extra_textures)) return rc;
  if (auto raw = a.get("--write-raw")) return write_raw_maps(*raw, maps, extra_textures);
  std::string out = a.get("--out").value_or("bench-results");
  auto ctx = gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief bench: %s\n", err.c_str());
    return kNoGpuContext;
  }
  if (a.has("--exact-check")) {
    std::vector<double> angles = {0, 30, 45, 60, 70, 75, 79.5, 80, 85, 89}, azimuths = {0, 30, 45, 60, 75};
    if (quick) angles = {60, 80, 89}, azimuths = {30, 75};
    double grid = quick ? 32 : ctx->is_software() ? 48 : 128;
    // --check-angles A,A... and --azimuths A,A...: the views; --grid N: rays per side.
    auto list = [&](const char* name, double lo, double hi, std::vector<double>* v) {
      auto text = a.get(name);
      if (!text) return true;
      v->clear();
      std::stringstream ss(*text);
      for (std::string t; std::getline(ss, t, ',');) {
        double x = 0;
        if (!parse_number(t, &x) || x < lo || x > hi) {
          std::fprintf(stderr, "relief bench: %s %s: expected a comma-separated list of numbers in [%g, %g]\n", name,
                       text->c_str(), lo, hi);
          return false;
        }
        v->push_back(x);
      }
      return !v->empty();
    };
    if (!list("--check-angles", 0, 90, &angles) || !list("--azimuths", -360, 360, &azimuths)) return kUsage;
    if (!read_numbers(a, "bench", {{"--grid", &grid, 1, 1024}})) return kUsage;
    if (grid != std::floor(grid)) {
      std::fprintf(stderr, "relief bench: --grid %g: expected a whole number\n", grid);
      return kUsage;
    }
    std::vector<bench::CheckRow> rows;
    if (!bench::exact_check(maps, bench::sweep_settings(), angles, azimuths, int(grid), depth, &rows, &err,
                            [](const std::string& l) { std::printf("%s\n", l.c_str()); std::fflush(stdout); })) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kShaderError;
    }
    bench::Provenance p = provenance(argv, *ctx);
    char depth_text[32];
    std::snprintf(depth_text, sizeof depth_text, "%g", depth);
    std::string header = "`" + p.command + "` on " + p.device + ", " + p.date + ": " + std::to_string(int(grid)) + "x" +
                         std::to_string(int(grid)) + " rays per view, depth " + depth_text;
    if (!bench::write_check(out, rows, header, int(grid), &err)) {
      std::fprintf(stderr, "relief bench: %s\n", err.c_str());
      return kIoError;
    }
    bool passed = bench::check_passed(rows);
    std::printf("wrote %s/check.csv, check.md%s\n", out.c_str(),
                passed ? "" : ": the check failed (a ray missed its first surface, or a stage was skipped)");
    return passed ? kOk : kCheckFailed;
  }
  bench::Options opt = !sizes.empty() ? bench::sweep_options(quick) : quick ? bench::quick_options() : bench::Options{};
  opt.software = ctx->is_software();
  opt.depth = depth;
  std::vector<bench::Case> cases;
  auto t0 = std::chrono::steady_clock::now();
  if (!bench::run(opt, maps, !sizes.empty() ? bench::sweep_settings() : bench::default_settings(quick), &cases, &err,
                  [](const std::string& l) { std::printf("%s\n", l.c_str()); std::fflush(stdout); })) {
    std::fprintf(stderr, "relief bench: %s\n", err.c_str());
    return kShaderError;
  }
  bench::Provenance p = provenance(argv, *ctx);
  if (!bench::write_results(out, cases, p, &err)) {
    std::fprintf(stderr, "relief bench: %s\n", err.c_str());
    return kIoError;
  }
  bool plotted = bench::plot(out, &err);
  if (!plotted) std::fprintf(stderr, "relief bench: %s\n", err.c_str());
  if (!sizes.empty() && !bench::plot_sizes(out, &err)) {  // sizes.md is written before gnuplot is tried
    std::fprintf(stderr, "relief bench: %s\n", err.c_str());
    plotted = false;
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%zu cases in %.0f s on %s\nwrote %s/results.csv, results.json, results.md%s\n", cases.size(), s,
              p.device.c_str(), out.c_str(), !plotted ? "" : sizes.empty() ? ", pareto.png" : ", pareto.png, sizes.md, sizes.png");
  for (const auto& sm : bench::summarize(cases))
    if (sm.pareto)
      std::printf("  Pareto %-10s %-44s cost %.2fx, p95 %.3f texels\n", sm.band.c_str(), sm.setting.label().c_str(), sm.cost, sm.p95);
  return plotted ? kOk : kIoError;
}

Command trace_command() {
  return {"trace",
          "  trace --height IMG --method ID -o hits.exr\n"
          "                                 run one stage (or the exact ground truth) for a grid of entry points\n"
          "  trace --material M.json        the same for a material's own displacement, as generated\n"
          "  trace --material M.json --scene S.gltf\n"
          "                                 every pixel a scene's camera sees, its error in screen pixels\n",
          kTraceHelp,
          {"--height", "--material", "--node", "--depth", "--method", "--set", "--view-angle", "--azimuth", "--size", "--wrap",
           "--texel-density", "--scene", "--camera", "-o", "--output"},
          {"--time"},
          cmd_trace};
}

Command bench_command() {
  return {"bench",
          "  bench [--quick] [--out DIR]    sweep methods x parameters x height maps x view angles: error and cost\n"
          "                                 (--material M.json or --height IMG: on your height field)\n",
          kBenchHelp,
          {"--out", "--write-raw", "--plot", "--material", "--node", "--height", "--depth", "--sizes", "--check-angles",
           "--azimuths", "--grid"},
          {"--quick", "--exact-check"},
          cmd_bench};
}

}  // namespace relief::cli
