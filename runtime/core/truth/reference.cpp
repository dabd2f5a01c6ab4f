#include "core/truth/reference.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/model/conventions.hpp"
#include "core/model/registry.hpp"

namespace relief {

namespace {
constexpr float kMinVzF = float(kMinVz);  // the stages clamp in float


float sanitize(float h) { return (h >= 0.0f) ? std::min(h, 1.0f) : 0.0f; }
float mixf(float a, float b, float t) { return a + (b - a) * t; }
}  // namespace

int wrap_mode(const std::string& wrap) { return wrap == "clamp" ? 1 : wrap == "mirror" ? 2 : 0; }

int wrap_index(int i, int n, int mode) {
  if (mode == 1) return std::clamp(i, 0, n - 1);
  if (mode == 2) {
    int m = ((i % (2 * n)) + 2 * n) % (2 * n);
    return m < n ? m : 2 * n - 1 - m;
  }
  return ((i % n) + n) % n;
}

int wrap_index(int i, int n, const std::string& wrap) { return wrap_index(i, n, wrap_mode(wrap)); }

float HeightSampler::texel(int i, int j) const {
  int x = wrap_index(i, image->width, wrap), y = wrap_index(j, image->height, wrap);
  return image->at(x, y, std::min(channel, image->channels - 1));
}

float HeightSampler::raw(glm::vec2 st) const {
  // Wrap the coordinate first (as GL does for repeat), so far-from-origin uvs keep their precision.
  float x = st.x * image->width - 0.5f, y = st.y * image->height - 0.5f;
  float fx = std::floor(x), fy = std::floor(y);
  int i = int(fx), j = int(fy);
  float tx = x - fx, ty = y - fy;
  float a = texel(i, j), b = texel(i + 1, j), c = texel(i, j + 1), d = texel(i + 1, j + 1);
  return mixf(mixf(a, b, tx), mixf(c, d, tx), ty);
}

float HeightSampler::operator()(glm::vec2 uv) const {
  ++fetches;
  float h = raw(uv * tiling + offset);
  if (invert) h = 1.0f - h;
  return sanitize(h * scale + bias);
}

glm::vec2 HeightSampler::texel_size() const {
  glm::vec2 size(std::max(image->width, 1), std::max(image->height, 1));
  return 1.0f / (size * glm::max(glm::abs(tiling), glm::vec2(1e-6f)));
}

HeightSampler HeightSampler::from_graph(const Graph& g, int height_node, const Image* image) {
  HeightSampler s;
  s.image = image;
  const Node* n = g.find(height_node);
  if (!n) return s;
  auto P = [&](const char* name) { return *g.param(*n, name); };
  static const char* kChannels[] = {"r", "g", "b", "a"};
  for (int c = 0; c < 4; ++c)
    if (P("channel").str == kChannels[c]) s.channel = c;
  s.invert = P("invert").num[0] != 0;
  s.scale = float(P("scale").num[0]);
  s.bias = float(P("bias").num[0]);
  s.tiling = {float(P("tiling").num[0]), float(P("tiling").num[1])};
  s.offset = {float(P("offset").num[0]), float(P("offset").num[1])};
  if (const Link* l = g.link_into({height_node, "map"}))
    if (const Node* tex = g.find(l->from.node)) s.wrap = g.param(*tex, "wrap")->str;
  return s;
}

namespace {

// One stage's frame on the CPU, as trace.glsl sets it up, and the steps the stage files share.
struct Ray {
  const Graph& g;
  const Node& n;
  const HeightSampler& H;
  glm::vec2 uv0;
  glm::vec3 V;
  float depth = 0, reference = 1, vz = 1;
  glm::vec2 delta{0.0f}, start{0.0f};

  Ray(const Graph& graph, const Node& node, const HeightSampler& h, glm::vec2 uv, glm::vec3 v)
      : g(graph), n(node), H(h), uv0(uv), V(v) {
    depth = float(P("depth"));
    reference = float(P("reference_plane"));
    vz = std::max(V.z, kMinVzF);
    delta = depth * glm::vec2(V) / vz;
    start = uv0 + (1.0f - reference) * delta;
  }
  double P(const char* name) const { return g.param(n, name)->num[0]; }
  float f(float d) const { return d - (1.0f - H(start - d * delta)); }
  // linear.glsl's relief_step_count.
  int steps() const {
    int lo = std::clamp(int(P("min_steps")), 1, kStepCap), hi = std::clamp(int(P("max_steps")), lo, kStepCap);
    return int(mixf(float(hi), float(lo), std::clamp(V.z, 0.0f, 1.0f)) + 0.5f);
  }
  // linear.glsl's relief_linear_search.
  void linear_search(int count, float& da, float& fa, float& db, float& fb) const {
    da = 0.0f;
    fa = -(1.0f - H(start));
    db = 0.0f;
    fb = fa;
    if (fa >= 0.0f) return;
    float step_d = 1.0f / float(count);
    db = 1.0f;
    fb = 0.0f;
    for (int i = 1; i <= count; ++i) {
      float d = float(i) * step_d;
      float fd = f(d);
      if (fd >= 0.0f) {
        db = d;
        fb = fd;
        return;
      }
      da = d;
      fa = fd;
    }
  }
  // parallax_slope.glsl's relief_slope_step with the normal from the height field.
  float slope_step(float t) const {
    glm::vec2 uv = uv0 - t * glm::vec2(V);
    float z = (H(uv) - reference) * depth;
    glm::vec2 e = H.texel_size();
    float hl = H(uv - glm::vec2(e.x, 0)), hr = H(uv + glm::vec2(e.x, 0));
    float hd = H(uv - glm::vec2(0, e.y)), hu = H(uv + glm::vec2(0, e.y));
    glm::vec3 N(-(hr - hl) / (2.0f * e.x) * depth, -(hu - hd) / (2.0f * e.y) * depth, 1.0f);
    N = glm::normalize(N);
    float t_new = glm::dot(N, glm::vec3(uv0 - uv, -z)) / std::max(glm::dot(N, V), kMinVzF);
    return std::clamp(t_new, -(1.0f - reference) * depth / vz, reference * depth / vz);
  }
  // binary.glsl's relief_bisect_bracket: halves [lo, hi] m times, keeping f at both ends.
  void bisect(float& lo, float& flo, float& hi, float& fhi, int m) const {
    m = std::clamp(m, 0, 32);
    for (int i = 0; i < m; ++i) {
      float mid = 0.5f * (lo + hi);
      float fm = f(mid);
      if (fm >= 0.0f) {
        hi = mid;
        fhi = fm;
      } else {
        lo = mid;
        flo = fm;
      }
    }
  }
  // binary.glsl's relief_bisect: the end below.
  float bisect(float lo, float hi, int m) const {
    float flo = -1.0f, fhi = 0.0f;
    bisect(lo, flo, hi, fhi, m);
    return hi;
  }
  // POM's rule: where the line through the bracket's ends crosses f = 0 (pom.glsl, relief.glsl).
  static float line_crossing(float da, float fa, float db, float fb) {
    float denom = fb - fa;
    float s = denom > 1e-7f ? -fa / denom : 1.0f;
    return mixf(da, db, std::clamp(s, 0.0f, 1.0f));
  }
  CpuHit from_t(float t) const {
    CpuHit hit;
    hit.d = depth > 0.0f ? std::clamp((1.0f - reference) + t * vz / depth, 0.0f, 1.0f) : 0.0f;
    hit.uv = uv0 - t * glm::vec2(V);
    return hit;
  }
  CpuHit at_d(float d) const {
    CpuHit hit;
    hit.d = d;
    hit.uv = start - d * delta;
    return hit;
  }
};

using Reference = CpuHit (*)(const Ray&);

// The stages with a CPU twin, keyed by the id their stage file declares.
const std::map<std::string, Reference>& references() {
  static const std::map<std::string, Reference> k = {
      {"parallax", [](const Ray& r) { return r.at_d(1.0f - r.H(r.uv0)); }},
      {"parallax_offset_limited",
       [](const Ray& r) {
         float h = r.H(r.uv0);
         CpuHit hit;
         hit.d = 1.0f - h;
         hit.uv = r.uv0 + (h - r.reference) * r.depth * glm::vec2(r.V);
         return hit;
       }},
      {"parallax_slope", [](const Ray& r) { return r.from_t(r.slope_step(0.0f)); }},
      {"parallax_iterative",
       [](const Ray& r) {
         int k = std::clamp(int(r.P("iterations")), 1, kStepCap);
         float t = 0.0f;
         for (int i = 0; i < k; ++i) t = r.slope_step(t);
         return r.from_t(t);
       }},
      {"linear",
       [](const Ray& r) {
         float da, fa, db, fb;
         r.linear_search(r.steps(), da, fa, db, fb);
         return r.at_d(db);
       }},
      {"pom",
       [](const Ray& r) {
         float da, fa, db, fb;
         r.linear_search(r.steps(), da, fa, db, fb);
         return r.at_d(db > da ? Ray::line_crossing(da, fa, db, fb) : db);
       }},
      {"relief",
       [](const Ray& r) {
         float da, fa, db, fb;
         r.linear_search(r.steps(), da, fa, db, fb);
         if (!(fb >= 0.0f && db > da)) return r.at_d(db);
         r.bisect(da, fa, db, fb, int(r.P("refine_steps")));
         return r.at_d(Ray::line_crossing(da, fa, db, fb));
       }},
      {"binary",
       [](const Ray& r) {
         return r.at_d(r.H(r.start) >= 1.0f ? 0.0f : r.bisect(0.0f, 1.0f, std::max(int(r.P("refine_steps")), 1)));
       }},
      {"secant",
       [](const Ray& r) {
         float f0 = -(1.0f - r.H(r.start)), f1 = r.H(r.start - r.delta);
         float a = 0.0f, fa = f0, b = 1.0f, fb = f1;
         if (f0 >= 0.0f) {
           b = 0.0f;
         } else {
           int m = std::clamp(int(r.P("refine_steps")), 1, 32);
           float tol = float(r.P("tolerance")), d = b;
           for (int i = 0; i < m; ++i) {
             float denom = fb - fa;
             float x = denom > 1e-7f ? a - fa * (b - a) / denom : 0.5f * (a + b);
             x = std::clamp(x, a, b);
             float fx = r.f(x);
             float moved = std::fabs(x - d);
             d = x;
             if (fx >= 0.0f) {
               b = x;
               fb = fx;
             } else {
               a = x;
               fa = fx;
             }
             if (moved <= tol) break;
           }
         }
         return r.at_d(b);
       }},
  };
  return k;
}

}  // namespace

bool has_cpu_reference(const NodeType& t) { return !t.user && references().count(t.id) > 0; }

CpuHit cpu_stage(const Graph& g, int stage, const HeightSampler& H, glm::vec2 uv0, glm::vec3 V) {
  const Node* n = g.find(stage);
  CpuHit hit;
  if (!n) return hit;
  auto it = references().find(n->type);
  if (it == references().end()) return hit;
  H.fetches = 0;
  hit = it->second(Ray(g, *n, H, uv0, V));
  hit.fetches = H.fetches;
  return hit;
}

}  // namespace relief
