#include "bench/bench.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/util/atomic_file.hpp"
#include "core/model/registry.hpp"
#include "gl/renderer.hpp"

namespace relief::bench {

namespace fs = std::filesystem;

std::string Setting::label() const {
  std::string s = method;
  for (const auto& [k, v] : params) {
    char buf[64];
    if (v.kind == ParamKind::Int) std::snprintf(buf, sizeof buf, " %s=%d", k.c_str(), int(v.num[0]));
    else if (v.kind == ParamKind::Enum) std::snprintf(buf, sizeof buf, " %s=%s", k.c_str(), v.str.c_str());
    else std::snprintf(buf, sizeof buf, " %s=%g", k.c_str(), v.num[0]);
    s += buf;
  }
  return s;
}

bool in_screen_pixels(const Setting& s) {
  for (const auto& [name, v] : s.params)
    if (name.size() > 3 && name.compare(name.size() - 3, 3, "_px") == 0 && v.num[0] > 0) return true;
  return false;
}

Options quick_options() {
  Options o;
  o.quick = true;
  o.grid = 40;
  o.width = 320;
  o.height = 180;
  o.warmup = 1;
  o.frames = 4;
  o.angles = {0, 30, 60, 80, 89};
  return o;
}

// Every parallax stage of the registry, with the settings its stage file's `@bench` lines declare (its defaults
// when it declares none): built-in and user stages alike.
std::vector<Setting> default_settings(bool quick) {
  std::vector<Setting> s;
  for (const NodeType* t : Registry::instance().of_family(Family::Parallax)) {
    if (t->has_branches) continue;  // a dispatch runs other stages; the fit makes those
    if (t->bench.empty()) s.push_back({t->id, {}});
    for (const auto& b : t->bench)
      if (quick ? b.quick : b.full) s.push_back({t->id, b.params});
  }
  return s;
}

namespace {
uint64_t mix64(uint64_t x) {  // splitmix64: the same numbers on every machine
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double unit(uint64_t a, uint64_t b) { return double(mix64(a * 0x100000001b3ull + b) >> 11) / double(1ull << 53); }
}  // namespace

Image sweep_map(int size) {
  size = std::max(size, 4);
  Image img(size, size, 1);
  const double tau = 6.283185307179586;
  // A smooth base, periodic so that the map repeats without a seam.
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      double u = (i + 0.5) / size, v = (j + 0.5) / size;
      img.at(i, j, 0) = float(0.18 + 0.08 * std::sin(tau * (u + 2 * v)) * std::cos(tau * (3 * u - v)) +
                              0.04 * std::sin(tau * 5 * u) * std::sin(tau * 4 * v));
    }
  // Spikes, octave by octave: radius 1/8 of the map at octave 0, halving; 3 * 2^o of them, so that each octave
  // covers half the area of the one before. A texel keeps the highest of what covers it.
  for (int o = 0;; ++o) {
    double r = double(size) / (8 << o);  // texels
    if (r < 1.0) break;
    int count = 3 << o;
    for (int k = 0; k < count; ++k) {
      double cx = unit(o, 3 * k) * size, cy = unit(o, 3 * k + 1) * size, peak = 0.35 + 0.65 * unit(o, 3 * k + 2);
      int x0 = int(std::floor(cx - r)), x1 = int(std::ceil(cx + r)), y0 = int(std::floor(cy - r)), y1 = int(std::ceil(cy + r));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          double dist = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
          if (dist >= r) continue;
          float h = float(peak * (1.0 - dist / r));
          float& t = img.at(((x % size) + size) % size, ((y % size) + size) % size, 0);
          t = std::max(t, h);
        }
    }
  }
  return img;
}

std::vector<Setting> sweep_settings() {
  std::vector<Setting> out;
  for (const NodeType* t : Registry::instance().of_family(Family::Parallax))
    for (const auto& b : t->bench)
      if (b.sweep) out.push_back({t->id, b.params});
  return out;
}

Options sweep_options(bool quick) {
  Options o = quick ? quick_options() : Options{};
  o.angles = {30, 60, 80, 89};
  if (!quick) o.grid = 64, o.warmup = 3, o.frames = 12;
  return o;
}

std::string angle_band(double angle) {
  if (angle <= 30) return "0-30 deg";
  if (angle <= 60) return "60 deg";
  return "80-89 deg";
}

namespace {

// texture -> height -> stage -> normal from height -> shade -> output; ids are fixed so traces can name them.
constexpr int kHeightNode = 2, kStageNode = 3;
}  // namespace

Graph bench_graph(const Setting& s, const HeightMap& map, double depth) {
  Graph g;
  auto node = [&](int id, const std::string& type, std::map<std::string, Value> params = {}) {
    Node n;
    n.id = id;
    n.type = type;
    n.params = std::move(params);
    g.nodes.push_back(n);
  };
  node(1, "texture", {{"file", Value::tex("mem-" + map.name)}, {"wrap", Value::e(map.wrap)}});
  node(kHeightNode, "height", map.height_params);
  std::map<std::string, Value> p = s.params;
  p["depth"] = Value::f(depth);
  p["reference_plane"] = Value::f(map.reference);
  node(kStageNode, s.method, p);
  node(5, "shade");
  node(6, "output");
  g.links = {{{1, "tex"}, {kHeightNode, "map"}}, {{kHeightNode, "field"}, {kStageNode, "field"}}, {{5, "color"}, {6, "color"}}};
  // Normals from the same height field at the hit, as a material made by relief new has them.
  if (const Registry::GeneratedNormal ns = Registry::instance().generated_normal_stage(false); ns.type) {
    std::map<std::string, Value> np;
    if (ns.type->param("depth")) np["depth"] = Value::f(depth);
    node(4, ns.type->id, np);
    g.links.push_back({{kHeightNode, "field"}, {4, ns.input}});
    g.links.push_back({{kStageNode, "uv"}, {4, "uv"}});
    g.links.push_back({{4, "normal"}, {5, "normal"}});
  }
  return g;
}

Graph floor_graph() {
  Graph g;
  Node shade, out;
  shade.id = 1;
  shade.type = "shade";
  out.id = 2;
  out.type = "output";
  g.nodes = {shade, out};
  g.links = {{{1, "color"}, {2, "color"}}};
  return g;
}

// A plane that fills the frame: positions span clip space, uv density one texel per pixel, the eye far
// along V so that every pixel sees the same tangent-space view vector.
Mesh screen_plane(int width, int height, const Image& tex) {
  Mesh m;
  float su = float(width) / std::max(1, tex.width), sv = float(height) / std::max(1, tex.height);
  const glm::vec2 corners[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (auto c : corners) {
    Vertex v;
    v.position = {c.x * 2 - 1, c.y * 2 - 1, 0};
    v.normal = {0, 0, 1};
    v.uv = {c.x * su, c.y * sv};
    v.tangent = {1, 0, 0, 1};
    m.vertices.push_back(v);
  }
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

Mesh screen_plane(int width, int height, const glm::dmat2& J) {
  Mesh m = screen_plane(width, height, Image{});
  for (Vertex& v : m.vertices) {
    const glm::dvec2 px((v.position.x + 1) * 0.5 * width, (v.position.y + 1) * 0.5 * height);
    v.uv = glm::vec2(J * px);
  }
  return m;
}

// The cost frame: the screen-filling plane seen along V.
gl::RenderOptions frame_options(const Options& opt, const Mesh& plane, glm::dvec3 V) {
  gl::RenderOptions ro;
  ro.width = opt.width;
  ro.height = opt.height;
  ro.samples = 1;
  ro.custom_mesh = &plane;
  ro.view_proj = glm::mat4(1.0f);
  ro.eye = glm::vec3(V * 1e4);
  return ro;
}

glm::dmat2 plane_footprint(const HeightSampler& h, glm::dvec3 V, double density) {
  glm::dvec2 t(h.texel_size());
  double len = glm::length(glm::dvec2(V));
  glm::dvec2 along = len > 1e-12 ? glm::dvec2(V) / len : glm::dvec2(1, 0), across(-along.y, along.x);
  double vz = std::max(std::abs(V.z), 1e-4);
  return glm::dmat2(density * across * t, density / vz * along * t);
}

double pixels_of(const glm::dmat2& J, glm::dvec2 duv) {
  double det = J[0][0] * J[1][1] - J[1][0] * J[0][1];
  if (!(std::abs(det) > 0)) return INFINITY;
  glm::dvec2 s(J[1][1] * duv.x - J[1][0] * duv.y, -J[0][1] * duv.x + J[0][0] * duv.y);
  return glm::length(s) / std::abs(det);
}

MetricsTally::Ray MetricsTally::add(glm::dvec2 uv, double d, double fetches, const ExactHit& e, const HeightSampler& h,
                                     glm::dvec2 uv0, glm::dvec3 V, double depth, const glm::dmat2* footprint,
                                     bool seen_misses) {
  ++rays_;
  fetches_ += fetches;
  Ray r;
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y) || !std::isfinite(d)) {
    ++bad_;
    r.kind = Kind::NonFinite;
    r.texels = r.pixels = INFINITY;
    return r;
  }
  r.texels = glm::length((uv - e.uv) / glm::dvec2(h.texel_size()));
  err_.push_back(r.texels);
  if (footprint) err_px_.push_back(r.pixels = pixels_of(*footprint, uv - e.uv));
  const bool far = r.texels > 1.0 && (!seen_misses || !footprint || r.pixels > 1.0);
  if (far && d > e.d && rises_above(h, uv0, V, depth, e.d, d)) {
    bool floor = d >= 1.0 - kFloorBand;
    ++(floor ? miss_ : wrong_);
    r.kind = floor ? Kind::NoHit : Kind::Hidden;
  }
  if (far && d < e.d) {
    ++early_;
    r.kind = Kind::Early;
  }
  return r;
}

Metrics MetricsTally::finish() {
  Metrics m;
  double total = std::max<double>(1.0, double(rays_));
  m.non_finite = bad_ / total;
  m.wrong_surface = wrong_ / total;
  m.no_hit = miss_ / total;
  m.early = early_ / total;
  m.fetches = fetches_ / total;
  // Mean, p95, p99 and max of the errors (left 0 when there are none).
  auto summarize = [](std::vector<double>& e, double* mean, double* p95, double* p99, double* max) {
    if (e.empty()) return;
    double sum = 0;
    for (double x : e) sum += x;
    *mean = sum / e.size();
    *max = *std::max_element(e.begin(), e.end());
    *p95 = percentile(e, 0.95);
    *p99 = percentile(e, 0.99);
  };
  summarize(err_, &m.mean, &m.p95, &m.p99, &m.max);
  summarize(err_px_, &m.mean_px, &m.p95_px, &m.p99_px, &m.max_px);
  return m;
}

void heat_color(double error, float* rgb) {
  double t = std::clamp((std::log10(std::max(error, 1e-4)) + 2.0) / 3.0, 0.0, 1.0);
  const float stops[5][3] = {{0.05f, 0.05f, 0.35f}, {0.1f, 0.45f, 0.8f}, {0.2f, 0.8f, 0.4f}, {0.95f, 0.85f, 0.2f}, {0.9f, 0.15f, 0.1f}};
  double s = t * 4.0;
  int i = std::min(3, int(s));
  float f = float(s - i);
  for (int c = 0; c < 3; ++c) rgb[c] = stops[i][c] * (1 - f) + stops[i + 1][c] * f;
}

Metrics compare(const Image& gpu, const std::vector<ExactHit>& exact, const HeightSampler& h, glm::dvec3 V, double depth,
                double reference, const glm::dmat2* footprint, std::vector<double>* per_ray, bool seen_misses) {
  int n = gpu.width;
  MetricsTally tally;
  glm::dvec2 shift = entry_shift(V, depth, reference);
  if (per_ray) per_ray->assign(size_t(n) * n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double e = tally.add({gpu.at(i, j, 0), gpu.at(i, j, 1)}, gpu.at(i, j, 2), gpu.at(i, j, 3), exact[size_t(j) * n + i], h,
                           glm::dvec2((i + 0.5) / n, (j + 0.5) / n) + shift, V, depth, footprint, seen_misses).texels;
      if (per_ray) (*per_ray)[size_t(j) * n + i] = e;
    }
  return tally.finish();
}

std::vector<ExactHit> exact_for(const MaterialStage& s, const HeightSampler& h, int n, glm::dvec3 V) {
  return exact_grid(h, n, V, s.depth, 0, entry_shift(V, s.depth, s.reference));
}

bool measure(gl::Tracer& tracer, const MaterialStage& s, const HeightSampler& h, int n, glm::dvec3 V, Measurement* m,
             std::string* error, const std::vector<ExactHit>* exact) {
  const glm::dmat2 footprint = plane_footprint(h, V, s.texel_density);
  // The rays stand for that plane's pixels: a footprint condition or a tolerance in pixels reads the same footprint
  // the errors in pixels are measured through (the fetches keep level 0).
  tracer.set_footprint(glm::vec2(footprint[0]), glm::vec2(footprint[1]));
  if (!tracer.run(n, glm::vec3(V), &m->hits, error)) return false;
  m->exact = exact ? *exact : exact_for(s, h, n, V);
  m->metrics = compare(m->hits, m->exact, h, V, s.depth, s.reference, &footprint, &m->error, s.misses_in_pixels);
  return true;
}

bool find_material_stage(const Graph& g, int node, MaterialStage* out, std::string* error) {
  const Registry& reg = Registry::instance();
  std::vector<const Node*> stages, vertex;
  for (const Node& n : g.nodes) {
    const NodeType* t = reg.find(n.type);
    if (!t) continue;
    if (t->family == Family::Parallax && (node < 0 || n.id == node)) stages.push_back(&n);
    if (t->family == Family::Displacement) vertex.push_back(&n);
  }
  if (node >= 0 && stages.empty()) {
    *error = g.find(node) ? "node " + std::to_string(node) + " (" + g.find(node)->type + ") is not a parallax stage"
                          : "the material has no node " + std::to_string(node);
    return false;
  }
  if (stages.empty()) {
    *error = vertex.empty() ? "the material has no parallax stage to trace"
                            : "the material displaces its mesh (" + vertex[0]->type +
                                  "): there is no per-pixel trace to measure; use a parallax stage";
    return false;
  }
  if (stages.size() > 1) {
    std::string ids;
    for (const Node* n : stages) ids += " " + std::to_string(n->id) + " (" + n->type + ")";
    *error = "the material has several parallax stages:" + ids + "; pick one with --node ID";
    return false;
  }
  const Node& s = *stages[0];
  MaterialStage m;
  m.stage = s.id;
  if (!height_of_stage(g, s.id, &m.height_node, &m.texture)) {
    *error = "node " + std::to_string(s.id) + " (" + s.type + "): its height field does not come from a height node fed by a texture";
    return false;
  }
  const Link* tl = g.link_into({m.height_node, "map"});
  m.texture_node = tl ? tl->from.node : -1;
  if (const Link* ul = g.link_into({s.id, "uv"})) {
    const Node* un = g.find(ul->from.node);
    if (un && un->type == "texcoord") {
      const Value* tiling = g.param(*un, "tiling");
      const Value* offset = g.param(*un, "offset");
      if (tiling) m.uv_scale = {tiling->num[0], tiling->num[1]};
      if (offset) m.uv_offset = {offset->num[0], offset->num[1]};
    } else {
      m.uv_problem = "node " + std::to_string(s.id) + " (" + s.type + ") takes its uv from node " + std::to_string(ul->from.node) +
                     (un ? " (" + un->type + ")" : "") + ", not from the mesh's uv or a texcoord node";
    }
  }
  m.graph = probe_graph(g, s.id);
  m.read_surface();
  *out = std::move(m);
  return true;
}

Graph probe_graph(const Graph& g, int stage) {
  Graph out = g;
  std::erase_if(out.links, [&](const Link& l) { return l.to.node == stage && (l.to.port == "uv" || l.to.port == "view"); });
  return out;
}

void MaterialStage::read_surface() {
  const Node* n = graph.find(stage);
  if (!n) return;
  if (const Value* d = graph.param(*n, "depth")) depth = d->num[0];
  if (const Value* r = graph.param(*n, "reference_plane")) reference = r->num[0];
}

bool height_of_stage(const Graph& g, int stage, int* height_node, std::string* texture_file) {
  const Link* hl = g.link_into({stage, "field"});
  const Node* hn = hl ? g.find(hl->from.node) : nullptr;
  const Link* tl = hn ? g.link_into({hn->id, "map"}) : nullptr;
  const Node* tn = tl ? g.find(tl->from.node) : nullptr;
  const Value* file = tn ? g.param(*tn, "file") : nullptr;
  if (!file) return false;
  *height_node = hn->id;
  *texture_file = file->str;
  return true;
}

namespace {
// The bench graphs' textures ("mem-<map.name>") from the maps in memory.
gl::ImageLoader map_loader(const std::vector<HeightMap>& maps) {
  return [&maps](const fs::path& p, std::string* err) -> std::optional<Image> {
    std::string name = p.filename().string();
    for (const auto& m : maps)
      if (name == "mem-" + m.name) return m.image;
    if (err) *err = "no such height map in the benchmark: " + name;
    return std::nullopt;
  };
}
}  // namespace

bool run(const Options& opt, const std::vector<HeightMap>& maps, const std::vector<Setting>& settings,
         std::vector<Case>* out, std::string* error, const std::function<void(const std::string&)>& progress) {
  gl::ImageLoader loader = map_loader(maps);
  CodegenOptions no_files;
  no_files.check_textures = false;
  gl::Renderer renderer(loader);
  gl::Tracer tracer(loader);
  size_t total = maps.size() * settings.size() * opt.angles.size(), done = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (const auto& map : maps) {
    Mesh plane = screen_plane(opt.width, opt.height, map.image);
    // Exact hits per angle, shared by every setting on this map.
    std::map<double, std::vector<ExactHit>> exact;
    Graph probe = bench_graph(Setting{}, map, opt.depth);  // the height node and texture (no stage needed)
    HeightSampler h = HeightSampler::from_graph(probe, kHeightNode, &map.image);
    MaterialStage surface;  // every setting's surface on this map: bench_graph gives each stage these
    surface.depth = opt.depth;
    surface.reference = map.reference;
    for (double a : opt.angles) exact[a] = exact_for(surface, h, opt.grid, view_vector(a, opt.azimuth));
    // The floor pass for each angle, timed in this run.
    std::map<double, double> floor_ms;
    if (!renderer.set_material(floor_graph(), "floor", error, no_files)) return false;
    for (double a : opt.angles)
      if (!renderer.time_frames(frame_options(opt, plane, view_vector(a, opt.azimuth)), opt.warmup, opt.frames,
                                opt.software, &floor_ms[a], error))
        return false;
    for (const auto& s : settings) {
      Graph g = bench_graph(s, map, opt.depth);
      std::string file = "bench:" + s.label();
      // A setting the device cannot hold (a distance volume past its 3D texture size) is skipped with its
      // reason, not the end of the sweep.
      std::string why;
      MaterialStage ms;
      if (!find_material_stage(g, kStageNode, &ms, error)) return false;
      if (!renderer.set_material(g, file, &why, no_files) || !tracer.set_stage(ms.graph, ms.stage, file, &why, false)) {
        done += opt.angles.size();
        if (progress) progress("skipped " + s.label() + " on " + map.name + ": " + why);
        continue;
      }
      for (double a : opt.angles) {
        glm::dvec3 V = view_vector(a, opt.azimuth);
        Measurement mm;
        if (!measure(tracer, ms, h, opt.grid, V, &mm, error, &exact[a])) return false;
        Case c;
        c.setting = s;
        c.map = map.name;
        c.angle = a;
        c.metrics = mm.metrics;
        if (!renderer.time_frames(frame_options(opt, plane, V), opt.warmup, opt.frames, opt.software, &c.ms, error))
          return false;
        c.floor_ms = floor_ms[a];
        if (progress) {
          ++done;
          double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          double eta = elapsed / done * double(total - done);
          char line[320];
          std::snprintf(line, sizeof line, "[%zu/%zu, %.0f s left] %-40s %-8s %4.0f deg: p95 %8.3f texels, %5.1f fetches, %6.3f ms (%.2fx floor)",
                        done, total, eta, s.label().c_str(), map.name.c_str(), a, c.metrics.p95, c.metrics.fetches, c.ms, c.cost());
          progress(line);
        }
        out->push_back(c);
      }
    }
  }
  return true;
}

bool exact_check(const std::vector<HeightMap>& maps, const std::vector<Setting>& settings, const std::vector<double>& angles,
                 const std::vector<double>& azimuths, int grid, double depth, std::vector<CheckRow>* out, std::string* error,
                 const std::function<void(const std::string&)>& progress) {
  gl::Tracer tracer(map_loader(maps));
  for (const auto& map : maps) {
    Graph probe = bench_graph(Setting{}, map, depth);
    HeightSampler h = HeightSampler::from_graph(probe, kHeightNode, &map.image);
    MaterialStage surface;
    surface.depth = depth;
    surface.reference = map.reference;
    std::map<std::pair<double, double>, std::vector<ExactHit>> exact;
    for (double a : angles)
      for (double az : azimuths) exact[{a, az}] = exact_for(surface, h, grid, view_vector(a, az));
    for (const auto& s : settings) {
      const NodeType* type = Registry::instance().find(s.method);
      if (!type || type->bake.empty()) continue;  // the exact stages are those that trace a bake
      Graph g = bench_graph(s, map, depth);
      MaterialStage ms;
      if (!find_material_stage(g, kStageNode, &ms, error)) return false;
      // A setting in screen pixels (a tolerance) is judged as the fit under a budget in pixels judges it: its rays
      // stand for a plane's pixels at one texel per pixel, and a miss is one over a texel and over a pixel.
      if (in_screen_pixels(s)) ms.misses_in_pixels = true;
      std::string why;
      if (!tracer.set_stage(ms.graph, ms.stage, "check:" + s.label(), &why, false)) {
        if (progress) progress("skipped " + s.label() + " on " + map.name + ": " + why);
        CheckRow r{s, map.name};
        r.skipped = why.empty() ? "the stage could not be set up" : why;
        out->push_back(r);
        continue;
      }
      double hidden = 0, early = 0;
      for (double a : angles)
        for (double az : azimuths) {
          Measurement mm;
          if (!measure(tracer, ms, h, grid, view_vector(a, az), &mm, error, &exact[{a, az}])) return false;
          out->push_back({s, map.name, a, az, mm.metrics});
          hidden += mm.metrics.missed();
          early += mm.metrics.early;
        }
      if (progress) {
        char line[256];
        double rays = double(grid) * grid;
        std::snprintf(line, sizeof line, "%-40s %-8s %zu views: %.0f rays missed their first surface, %.0f stopped early",
                      s.label().c_str(), map.name.c_str(), angles.size() * azimuths.size(), hidden * rays, early * rays);
        progress(line);
      }
    }
  }
  return true;
}

bool check_passed(const std::vector<CheckRow>& rows) {
  for (const auto& r : rows)
    if (!r.skipped.empty() || r.metrics.missed() > 0) return false;
  return true;
}

bool write_check(const fs::path& dir, const std::vector<CheckRow>& rows, const std::string& header, int grid,
                 std::string* error) {
  std::ostringstream csv, md;
  csv << "method,setting,map,angle,azimuth,p99,max,wrong_surface,no_hit,early,non_finite,max_px\n";
  double rays = double(grid) * grid;
  std::map<std::string, std::array<double, 6>> sum;  // views, hidden surface, no hit, early, worst p99, worst max px
  std::vector<std::string> order, skipped;
  for (const auto& r : rows) {
    if (!r.skipped.empty()) {
      std::string why = r.skipped;
      std::replace(why.begin(), why.end(), '\n', ' ');
      skipped.push_back("- " + r.setting.label() + " on " + r.map + ": " + why);
      continue;
    }
    const Metrics& m = r.metrics;
    char line[320];
    std::snprintf(line, sizeof line, "%s,\"%s\",%s,%g,%g,%.6f,%.6f,%.8f,%.8f,%.8f,%.8f,%.6f\n", r.setting.method.c_str(),
                  r.setting.label().c_str(), r.map.c_str(), r.angle, r.azimuth, m.p99, m.max, m.wrong_surface, m.no_hit,
                  m.early, m.non_finite, m.max_px);
    csv << line;
    std::string key = r.setting.label();
    if (!sum.count(key)) order.push_back(key), sum[key] = {0, 0, 0, 0, 0, 0};
    auto& t = sum[key];
    t[0] += 1;
    t[1] += std::round(m.wrong_surface * rays);
    t[2] += std::round(m.no_hit * rays);
    t[3] += std::round(m.early * rays);
    t[4] = std::max(t[4], m.p99);
    t[5] = std::max(t[5], m.max_px);
  }
  md << header << "\n\n| setting | views | rays on hidden surfaces | no hit | stopped early | worst p99 (texels) | worst ray (pixels, at one texel per pixel) |\n|---|---|---|---|---|---|---|\n";
  for (const auto& k : order) {
    const auto& t = sum[k];
    char line[320];
    std::snprintf(line, sizeof line, "| %s | %.0f | %.0f | %.0f | %.0f of %.0f | %.4f | %.4f |\n", k.c_str(), t[0], t[1], t[2], t[3],
                  t[0] * rays, t[4], t[5]);
    md << line;
  }
  if (!skipped.empty()) {
    md << "\nSkipped (the check fails: these were not traced):\n\n";
    for (const auto& l : skipped) md << l << "\n";
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  return write_file_atomic(dir / "check.csv", csv.str(), error) && write_file_atomic(dir / "check.md", md.str(), error);
}

std::vector<Summary> summarize(const std::vector<Case>& cases) {
  std::vector<Summary> out;
  std::map<std::pair<std::string, std::string>, std::vector<const Case*>> groups;
  std::vector<std::string> order;
  for (const auto& c : cases) {
    auto key = std::make_pair(angle_band(c.angle), c.setting.label());
    if (!groups.count(key)) order.push_back(key.first + "\n" + key.second);
    groups[key].push_back(&c);
  }
  for (const auto& [key, list] : groups) {
    Summary s;
    s.band = key.first;
    s.setting = list.front()->setting;
    for (const Case* c : list) {
      s.cost += c->cost();
      s.p95 += c->metrics.p95;
      s.mean += c->metrics.mean;
      s.wrong_surface += c->metrics.wrong_surface;
      s.fetches += c->metrics.fetches;
    }
    double n = double(list.size());
    s.cost /= n;
    s.p95 /= n;
    s.mean /= n;
    s.wrong_surface /= n;
    s.fetches /= n;
    out.push_back(s);
  }
  for (auto& a : out) {
    a.pareto = true;
    for (const auto& b : out)
      if (&a != &b && b.band == a.band && b.cost <= a.cost && b.p95 <= a.p95 && (b.cost < a.cost || b.p95 < a.p95))
        a.pareto = false;
  }
  std::sort(out.begin(), out.end(), [](const Summary& a, const Summary& b) {
    return a.band != b.band ? a.band < b.band : a.cost < b.cost;
  });
  return out;
}

namespace {
// results.md: the per-band tables (Pareto settings marked) and every case; the Pareto settings as JSON.
std::string results_markdown(const std::vector<Case>& cases, const Provenance& p, nlohmann::ordered_json* pareto_out) {
  std::vector<Summary> sum = summarize(cases);
  nlohmann::ordered_json pareto = nlohmann::ordered_json::array();
  std::ostringstream md;
  md << "Command: `" << p.command << "`  \nDevice: " << p.device << "  \nDate: " << p.date << "\n\n";
  md << "Cost is the frame time of the material's full shader on a plane filling the frame, divided by a floor pass "
        "(shading only) timed in the same run; error is the hit-uv distance to the exact intersection, in texels.\n\n";
  std::string band;
  for (const auto& s : sum) {
    if (s.band != band) {
      band = s.band;
      md << "\n### " << band << " (mean over maps and angles)\n\n| setting | cost (x floor) | fetches | mean err | p95 err | "
            "hidden surface | Pareto |\n|---|---|---|---|---|---|---|\n";
    }
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %.2f | %.1f | %.3f | %.3f | %.1f%% | %s |\n", s.setting.label().c_str(), s.cost,
                  s.fetches, s.mean, s.p95, 100 * s.wrong_surface, s.pareto ? "**yes**" : "");
    md << line;
    if (s.pareto) pareto.push_back({{"band", s.band}, {"setting", s.setting.label()}, {"cost", s.cost}, {"p95", s.p95}});
  }
  if (pareto_out) *pareto_out = pareto;
  md << "\n### Every case\n\n| setting | map | angle | mean | p95 | p99 | max | hidden | no hit | non-finite | fetches | ms | floor ms | cost |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : cases) {
    const Metrics& m = c.metrics;
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %s | %g | %.3f | %.3f | %.3f | %.3f | %.1f%% | %.1f%% | %.1f%% | %.1f | %.3f | %.3f | %.2f |\n",
                  c.setting.label().c_str(), c.map.c_str(), c.angle, m.mean, m.p95, m.p99, m.max, 100 * m.wrong_surface,
                  100 * m.no_hit, 100 * m.non_finite, m.fetches, c.ms, c.floor_ms, c.cost());
    md << line;
  }
  return md.str();
}
}  // namespace

bool write_results(const fs::path& dir, const std::vector<Case>& cases, const Provenance& p, std::string* error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::ostringstream csv;
  csv << "method,setting,map,angle,band,mean,p95,p99,max,wrong_surface,no_hit,non_finite,fetches,ms,floor_ms,cost\n";
  nlohmann::ordered_json js = {{"command", p.command}, {"device", p.device}, {"date", p.date}};
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& c : cases) {
    const Metrics& m = c.metrics;
    char line[512];
    std::snprintf(line, sizeof line, "%s,\"%s\",%s,%g,%s,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.5g,%.4g,%.5g,%.5g,%.4g\n",
                  c.setting.method.c_str(), c.setting.label().c_str(), c.map.c_str(), c.angle, angle_band(c.angle).c_str(),
                  m.mean, m.p95, m.p99, m.max, m.wrong_surface, m.no_hit, m.non_finite, m.fetches, c.ms, c.floor_ms, c.cost());
    csv << line;
    rows.push_back({{"method", c.setting.method}, {"setting", c.setting.label()}, {"map", c.map}, {"angle", c.angle},
                    {"mean", m.mean}, {"p95", m.p95}, {"p99", m.p99}, {"max", m.max}, {"wrong_surface", m.wrong_surface},
                    {"no_hit", m.no_hit}, {"non_finite", m.non_finite}, {"fetches", m.fetches}, {"ms", c.ms},
                    {"floor_ms", c.floor_ms}, {"cost", c.cost()}});
  }
  js["cases"] = rows;
  nlohmann::ordered_json pareto;
  std::string md = results_markdown(cases, p, &pareto);
  js["pareto"] = pareto;
  return write_file_atomic(dir / "results.csv", csv.str(), error) &&
         write_file_atomic(dir / "results.json", js.dump(2) + "\n", error) &&
         write_file_atomic(dir / "results.md", md, error);
}

namespace {
// The cases of dir/results.csv (so that plots can be made from results copied off another machine); each case's
// setting is its label.
bool read_cases(const fs::path& dir, std::vector<Case>* cases, std::string* error) {
  std::ifstream in(dir / "results.csv");
  if (!in) {
    if (error) *error = (dir / "results.csv").string() + ": cannot read";
    return false;
  }
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    // method,"setting",map,angle,band,mean,p95,p99,max,wrong,no_hit,non_finite,fetches,ms,floor_ms,cost
    auto q1 = line.find('"'), q2 = line.find('"', q1 + 1);
    if (q1 == std::string::npos || q2 == std::string::npos) continue;
    Case c;
    std::string label = line.substr(q1 + 1, q2 - q1 - 1);
    std::istringstream rest(line.substr(q2 + 2));
    std::vector<std::string> f;
    for (std::string x; std::getline(rest, x, ',');) f.push_back(x);
    if (f.size() < 14) continue;
    c.map = f[0];
    c.angle = std::atof(f[1].c_str());
    c.metrics.mean = std::atof(f[3].c_str());
    c.metrics.p95 = std::atof(f[4].c_str());
    c.metrics.p99 = std::atof(f[5].c_str());
    c.metrics.max = std::atof(f[6].c_str());
    c.metrics.wrong_surface = std::atof(f[7].c_str());
    c.metrics.no_hit = std::atof(f[8].c_str());
    c.metrics.non_finite = std::atof(f[9].c_str());
    c.metrics.fetches = std::atof(f[10].c_str());
    c.ms = std::atof(f[11].c_str());
    c.floor_ms = std::atof(f[12].c_str());
    // The label carries the parameters; keep it as the identity of the setting.
    c.setting.method = label;
    cases->push_back(c);
  }
  return true;
}

}  // namespace

bool run_gnuplot(const fs::path& scratch, const std::string& script_text, std::string* error) {
  std::string script = (scratch / "plot.gnuplot").string();
  std::ofstream(script) << script_text;
  std::string cmd = "gnuplot '" + script + "' 2>&1";
  int rc = std::system(cmd.c_str());
  std::error_code ec;
  fs::remove_all(scratch, ec);
  if (rc != 0) {
    if (error) *error = "gnuplot failed (exit " + std::to_string(rc) + "); is gnuplot installed (apt-get install gnuplot-nox)?";
    return false;
  }
  return true;
}

bool plot(const fs::path& dir, std::string* error) {
  std::vector<Case> cases;
  if (!read_cases(dir, &cases, error)) return false;
  // Results merged from several runs come as a CSV alone: their tables, with the provenance in provenance.txt
  // (three lines: command, device, date).
  if (!fs::exists(dir / "results.md")) {
    Provenance p{"(see provenance.txt)", "unknown", "unknown"};
    std::ifstream prov(dir / "provenance.txt");
    std::getline(prov, p.command);
    std::getline(prov, p.device);
    std::getline(prov, p.date);
    if (!write_file_atomic(dir / "results.md", results_markdown(cases, p, nullptr), error)) return false;
  }
  std::vector<Summary> sum = summarize(cases);
  std::vector<std::string> bands = {"0-30 deg", "60 deg", "80-89 deg"};
  // gnuplot's inputs go to a scratch folder; only the picture lands in `dir`.
  fs::path scratch = fs::temp_directory_path() / ("relief-plot-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::create_directories(scratch, ec);
  // Each panel's plot area is fixed in screen coordinates, so that labels can be placed in pixels: greedily,
  // nearest first, where they overlap no other label and no point, with a leader line when moved away.
  const double W = 1800, H = 640, bottom = 0.12, top = 0.86;
  std::ostringstream gp;
  gp << "set terminal pngcairo size " << W << "," << H << " font ',10'\nset output '" << (dir / "pareto.png").string() << "'\n"
     << "set multiplot title 'Relief: error vs cost per angle band (Pareto front in red)'\n"
     << "set logscale y\nset xlabel 'cost (frame time / floor pass)'\nset ylabel 'p95 hit error (texels)' offset 1,0\n"
     << "set grid\nset key off\n";
  for (size_t b = 0; b < bands.size(); ++b) {
    std::string all = (scratch / ("band" + std::to_string(b) + ".dat")).string();
    std::string front = (scratch / ("band" + std::to_string(b) + "_front.dat")).string();
    std::ofstream fa(all), ff(front);
    struct P {
      double x, y;
      std::string name;
      bool front;
    };
    std::vector<P> pts;
    for (const auto& s : sum) {
      if (s.band != bands[b]) continue;
      std::string name = s.setting.method;
      std::replace(name.begin(), name.end(), ' ', '_');
      pts.push_back({s.cost, std::max(s.p95, 1e-3), name, s.pareto});
      fa << s.cost << " " << std::max(s.p95, 1e-3) << "\n";
      if (s.pareto) ff << s.cost << " " << std::max(s.p95, 1e-3) << "\n";
    }
    if (pts.empty()) fa << "1 1\n";
    double xmax = 1, ymax = 1;
    for (const auto& p : pts) xmax = std::max(xmax, p.x), ymax = std::max(ymax, p.y);
    xmax *= 1.08;
    ymax = std::pow(10.0, std::ceil(std::log10(ymax) + 1e-9));
    double left = double(b) / 3 + 0.045, right = double(b + 1) / 3 - 0.012;
    auto sx = [&](double x) { return (left + x / xmax * (right - left)) * W; };
    auto sy = [&](double y) { return (bottom + (std::log10(y) + 3) / (std::log10(ymax) + 3) * (top - bottom)) * H; };
    gp << "set lmargin at screen " << left << "\nset rmargin at screen " << right << "\nset bmargin at screen " << bottom
       << "\nset tmargin at screen " << top << "\nset xrange [0:" << xmax << "]\nset yrange [0.001:" << ymax << "]\n"
       << "unset label\nunset arrow\n";
    struct Box {
      double x0, y0, x1, y1;
    };
    std::vector<Box> taken;
    for (const auto& p : pts) taken.push_back({sx(p.x) - 5, sy(p.y) - 5, sx(p.x) + 5, sy(p.y) + 5});
    int n = 0;
    for (const auto& p : pts) {
      if (!p.front) continue;
      double w = 6.0 * double(p.name.size()) + 4, h = 12, px = sx(p.x), py = sy(p.y);
      bool placed = false;
      for (double r : {10.0, 26.0, 44.0, 66.0, 92.0}) {
        for (int k = 0; k < 8 && !placed; ++k) {
          double a = M_PI / 4 * k + M_PI / 4;  // up-right first, then around
          // A point on the floor (p95 below 0.001 texel: exact) is labelled from above, so that its leader line
          // is not hidden by the axis and its label is not read as another floor point's.
          if (p.y <= 1e-3 && std::sin(a) < 0.5) continue;
          double cx = px + r * std::cos(a), cy = py + r * std::sin(a);
          // The box sits on the side of its anchor away from the point.
          Box bx{std::cos(a) >= -1e-9 ? cx : cx - w, std::sin(a) >= -1e-9 ? cy : cy - h, 0, 0};
          bx.x1 = bx.x0 + w;
          bx.y1 = bx.y0 + h;
          if (bx.x0 < left * W || bx.x1 > right * W || bx.y0 < bottom * H || bx.y1 > top * H) continue;
          bool clash = false;
          for (const auto& t : taken) clash |= !(bx.x1 < t.x0 || bx.x0 > t.x1 || bx.y1 < t.y0 || bx.y0 > t.y1);
          if (clash) continue;
          taken.push_back(bx);
          placed = true;
          gp << "set label " << ++n << " '" << p.name << "' at screen " << bx.x0 / W << "," << (bx.y0 + 3) / H
             << " left font ',8' noenhanced\n";
          if (r > 10) {
            double ax = std::clamp(px, bx.x0, bx.x1), ay = std::clamp(py, bx.y0, bx.y1);
            gp << "set arrow from first " << p.x << "," << p.y << " to screen " << ax / W << "," << ay / H
               << " nohead lw 0.5 lc rgb '#909090'\n";
          }
        }
        if (placed) break;
      }
    }
    gp << "set title '" << bands[b] << "'\nplot '" << all << "' using 1:2 with points pt 7 ps 1 lc rgb '#4060a0', '"
       << front << "' using 1:2 with linespoints pt 7 ps 1.3 lw 2 lc rgb '#c03030'\n";
  }
  gp << "unset multiplot\n";
  return run_gnuplot(scratch, gp.str(), error);
}

bool plot_sizes(const fs::path& dir, std::string* error) {
  std::vector<Case> all;
  if (!read_cases(dir, &all, error)) return false;
  // (angle, setting) -> size -> case
  std::map<double, std::map<std::string, std::map<int, const Case*>>> by;
  std::set<int> sizes;
  std::vector<std::string> order;
  for (const auto& c : all) {
    if (c.map.rfind("size", 0) != 0) continue;
    int n = std::atoi(c.map.c_str() + 4);
    if (n <= 0) continue;
    sizes.insert(n);
    by[c.angle][c.setting.method][n] = &c;
    if (std::find(order.begin(), order.end(), c.setting.method) == order.end()) order.push_back(c.setting.method);
  }
  if (sizes.empty()) {
    if (error) *error = (dir / "results.csv").string() + ": no size<N> maps (make it with --sizes)";
    return false;
  }
  int smallest = *sizes.begin(), largest = *sizes.rbegin();
  std::ostringstream md;
  md << "Cost (frame time / floor pass) and p95 hit error (texels) against map size; the last column is the "
        "largest size's cost over the smallest's.\n";
  for (const auto& [angle, settings] : by) {
    md << "\n#### " << angle << " deg\n\n| setting |";
    for (int n : sizes) md << " " << n << "\u00b2 cost | p95 |";
    md << " " << largest << "\u00b2 / " << smallest << "\u00b2 |\n|---|";
    for (size_t k = 0; k < sizes.size(); ++k) md << "---|---|";
    md << "---|\n";
    for (const auto& name : order) {
      auto it = settings.find(name);
      if (it == settings.end()) continue;
      md << "| " << name << " |";
      for (int n : sizes) {
        auto c = it->second.find(n);
        char cell[96];
        if (c == it->second.end()) std::snprintf(cell, sizeof cell, " | |");
        else std::snprintf(cell, sizeof cell, " %.2f | %.3f |", c->second->cost(), c->second->metrics.p95);
        md << cell;
      }
      auto a = it->second.find(smallest), b = it->second.find(largest);
      char ratio[32] = "";
      if (a != it->second.end() && b != it->second.end() && a->second->cost() > 0)
        std::snprintf(ratio, sizeof ratio, "%.2f", b->second->cost() / a->second->cost());
      md << " " << ratio << " |\n";
    }
  }
  if (!write_file_atomic(dir / "sizes.md", md.str(), error)) return false;
  fs::path scratch = fs::temp_directory_path() / ("relief-plot-sizes-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::create_directories(scratch, ec);
  const int panels = int(by.size());
  std::ostringstream gp;
  gp << "set terminal pngcairo size " << 480 * panels << ",520 font ',10'\nset output '" << (dir / "sizes.png").string() << "'\n"
     << "set multiplot layout 1," << panels << " title 'Relief: cost against map size (frame time / floor pass)'\n"
     << "set logscale x 2\nset logscale y\nset xlabel 'map size (texels per side)'\nset ylabel 'cost (x floor)'\n"
     << "set grid\nset key top left font ',8' noenhanced\nset xrange [" << smallest / 1.3 << ":" << largest * 1.3 << "]\n"
     << "set xtics (";
  bool first = true;
  for (int n : sizes) gp << (first ? "" : ", ") << "'" << n << "' " << n, first = false;
  gp << ")\n";
  for (const auto& [angle, settings] : by) {
    // Headroom above the lines for the key (log scale: a factor).
    double lo = 1e30, hi = 0;
    for (const auto& [name, per_size] : settings)
      for (const auto& [n, c] : per_size) lo = std::min(lo, c->cost()), hi = std::max(hi, c->cost());
    if (hi > 0) gp << "set yrange [" << std::max(lo / 1.5, 1e-3) << ":" << hi * 40 << "]\n";
    gp << "set title '" << angle << " deg'\nplot ";
    int k = 0;
    for (const auto& name : order) {
      auto it = settings.find(name);
      if (it == settings.end()) continue;
      std::string file = (scratch / ("a" + std::to_string(int(angle)) + "_" + std::to_string(k) + ".dat")).string();
      std::ofstream f(file);
      for (const auto& [n, c] : it->second) f << n << " " << std::max(c->cost(), 1e-3) << "\n";
      gp << (k ? ", " : "") << "'" << file << "' using 1:2 with linespoints lw 2 pt 7 title '" << name << "'";
      ++k;
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  return run_gnuplot(scratch, gp.str(), error);
}

}  // namespace relief::bench
