#include "gl/gpu_bake.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <optional>
#include <vector>

#include "bake/bake.hpp"
#include "gl/renderer.hpp"

namespace relief::gl {

namespace {

// Every baker's preamble: the height texture the renderer samples (level 0 by texelFetch: no filter, no wrap),
// read through the height node's mapping (channel, invert, scale, bias, sanitized as the CPU bakers'
// mapped_grid does it), its size and wrap, and the CPU baker's helpers. `precise` keeps the compiler from fusing or
// reordering what the CPU bakers compute step by step.
const char* kCommon = R"(#version 430
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
uniform sampler2D u_src;
uniform int u_channel;
uniform bool u_invert;
uniform float u_scale, u_bias;
uniform ivec2 u_size;
uniform int u_mode;  // 0 repeat, 1 clamp, 2 mirror
int wrap_index(int i, int n, int mode) {
    if (mode == 1) return clamp(i, 0, n - 1);
    if (mode == 2) {
        int m = (i >= 0 ? i : -1 - i) % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
    }
    return i >= 0 ? i % n : (n - 1) - ((-1 - i) % n);
}
float mapped(ivec2 t) {
    float v = texelFetch(u_src, t, 0)[u_channel];
    if (u_invert) v = 1.0 - v;
    precise float m = v * u_scale + u_bias;
    return m >= 0.0 ? min(m, 1.0) : 0.0;  // NaN -> 0
}
float at(int i, int j) { return mapped(ivec2(wrap_index(i, u_size.x, u_mode), wrap_index(j, u_size.y, u_mode))); }
float cell_max(int i, int j) { return max(max(at(i, j), at(i + 1, j)), max(at(i, j + 1), at(i + 1, j + 1))); }
float cell_min(int i, int j) { return min(min(at(i, j), at(i + 1, j)), min(at(i, j + 1), at(i + 1, j + 1))); }
)";

// The pyramid (R the maxima, G the minima): the header, the texel rows and level 0 (the cells' extremes).
const char* kPyramidBase = R"(
layout(rg32f, binding = 0) uniform writeonly image2D u_out;
uniform int u_row0;
uniform int u_levels;
void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (t.x >= u_size.x || t.y >= u_size.y) return;
    imageStore(u_out, ivec2(t.x, 1 + t.y), vec4(at(t.x, t.y)));
    imageStore(u_out, ivec2(t.x, u_row0 + t.y), vec4(cell_max(t.x, t.y), cell_min(t.x, t.y), 0.0, 0.0));
    if (t == ivec2(0)) {
        imageStore(u_out, ivec2(0, 0), vec4(float(u_size.x), 0.0, 0.0, 0.0));
        imageStore(u_out, ivec2(1, 0), vec4(float(u_size.y), 0.0, 0.0, 0.0));
        imageStore(u_out, ivec2(2, 0), vec4(float(u_levels), 0.0, 0.0, 0.0));
    }
}
)";

// One pyramid level from the level below it (same image, other rows).
const char* kPyramidLevel = R"(
layout(rg32f, binding = 0) uniform image2D u_out;
uniform ivec2 u_child;  // the level below: nodes across and down
uniform ivec2 u_level;
uniform int u_prev, u_off;
// Child (x, y) of the level below merged into the extremes v.
vec2 merge(vec2 v, int x, int y) {
    vec2 c = imageLoad(u_out, ivec2(x, u_prev + y)).rg;
    return vec2(max(v.x, c.x), min(v.y, c.y));
}
void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (t.x >= u_level.x || t.y >= u_level.y) return;
    int x = 2 * t.x, y = 2 * t.y;
    vec2 v = imageLoad(u_out, ivec2(x, u_prev + y)).rg;
    if (x + 1 < u_child.x) v = merge(v, x + 1, y);
    if (y + 1 < u_child.y) {
        v = merge(v, x, y + 1);
        if (x + 1 < u_child.x) v = merge(v, x + 1, y + 1);
    }
    imageStore(u_out, ivec2(t.x, u_off + t.y), vec4(max(v, 0.0), 0.0, 0.0));
}
)";

// The distance volume, step 1: each column's highest slice the relief reaches into (its cell maximum at or
// above the slice's bottom; the bottoms come from the CPU, computed as the CPU baker does).
const char* kDistanceTop = R"(
layout(std430, binding = 1) readonly buffer Bottoms { float bottom[]; };
layout(std430, binding = 2) writeonly buffer Tops { int top_slice[]; };
uniform int u_slices;
void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (t.x >= u_size.x || t.y >= u_size.y) return;
    float cm = cell_max(t.x, t.y);
    int K = -1;
    for (int k = 0; k < u_slices; ++k)
        if (cm >= bottom[k]) K = k;
    top_slice[t.y * u_size.x + t.x] = K;
}
)";

// Step 2: the Chebyshev distance is separable, min over (x', y') of max(|dx|, |dy|, dz) =
// min over y' of max(|dy|, min over x' of max(|dx|, dz)). This pass takes the inner min along x.
const char* kDistanceX = R"(
layout(std430, binding = 2) readonly buffer Tops { int top_slice[]; };
layout(r8ui, binding = 0) uniform writeonly uimage3D u_g;
uniform int u_slices;
const int kMax = RELIEF_MAX_DISTANCE;
void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (v.x >= u_size.x || v.y >= u_size.y || v.z >= u_slices) return;
    int g = kMax;
    for (int o = -(kMax - 1); o <= kMax - 1; ++o) {
        int x = v.x + o;
        if (u_mode == 0) x = wrap_index(x, u_size.x, 0);
        else if (x < 0 || x >= u_size.x) continue;  // clamp and mirror: the distance within the map
        int K = top_slice[v.y * u_size.x + x];
        int dz = K < 0 ? kMax : max(0, v.z - K);
        g = min(g, max(abs(o), dz));
    }
    imageStore(u_g, v, uvec4(uint(g)));
}
)";

// Step 3: the outer min along y, capped like the CPU baker's; the last layer gets the texel heights. Written as
// R32F (one slice per texel) or, for the 8-bit form (BakeInfo::packed), four slices per RGBA8 texel stored as its
// bytes (an rgba8ui image: exact), and the heights' float bytes.
const char* kDistanceYCommon = R"(
layout(r8ui, binding = 0) uniform readonly uimage3D u_g;
uniform int u_slices;
const int kMax = RELIEF_MAX_DISTANCE;
int distance_at(ivec3 v) {
    int D = kMax;
    for (int o = -(kMax - 1); o <= kMax - 1; ++o) {
        int y = v.y + o;
        if (u_mode == 0) y = wrap_index(y, u_size.y, 0);
        else if (y < 0 || y >= u_size.y) continue;
        D = min(D, max(abs(o), int(imageLoad(u_g, ivec3(v.x, y, v.z)).r)));
    }
    return D;
}
)";
const std::string kDistanceY = std::string(kDistanceYCommon) + R"(
layout(r32f, binding = 1) uniform writeonly image3D u_out;
void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (v.x >= u_size.x || v.y >= u_size.y || v.z >= u_slices) return;
    imageStore(u_out, v, vec4(float(distance_at(v))));
    if (v.z == 0) imageStore(u_out, ivec3(v.xy, u_slices), vec4(at(v.x, v.y)));
}
)";

const std::string kDistanceYPacked = std::string(kDistanceYCommon) + R"(
layout(rgba8ui, binding = 1) uniform writeonly uimage3D u_out;
void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    int layers = (u_slices + 3) / 4;
    if (v.x >= u_size.x || v.y >= u_size.y || v.z >= layers) return;
    uvec4 dists = uvec4(kMax);
    for (int c = 0; c < 4; ++c)
        if (4 * v.z + c < u_slices) dists[c] = uint(distance_at(ivec3(v.xy, 4 * v.z + c)));
    imageStore(u_out, v, dists);
    if (v.z == 0) {
        uint bits = floatBitsToUint(at(v.x, v.y));
        imageStore(u_out, ivec3(v.xy, layers), uvec4(bits & 255u, (bits >> 8) & 255u, (bits >> 16) & 255u, bits >> 24));
    }
}
)";

// The cone map: the CPU baker's branch and bound over the max pyramid, one texel per invocation.
const char* kCone = R"(
uniform sampler2D u_pyr;
layout(rg32f, binding = 0) uniform writeonly image2D u_out;
uniform int u_levels;
uniform int u_row[16];
uniform ivec2 u_lsize[16];
uniform ivec2 u_origin;  // of the tile this dispatch bakes
const float kMaxCone = RELIEF_MAX_CONE;
float node_bound(int level, int x, int y, int px, int py, int i, int j, float ht) {
    int W = u_size.x, H = u_size.y;
    float x0 = float((x << level) + px * W), x1 = float(min((x + 1) << level, W) + px * W);
    float y0 = float((y << level) + py * H), y1 = float(min((y + 1) << level, H) + py * H);
    precise float dx = max(max(x0 - float(i), 0.0), float(i) - x1);
    precise float dy = max(max(y0 - float(j), 0.0), float(j) - y1);
    precise float dist = sqrt(dx * dx + dy * dy);
    precise float rise = texelFetch(u_pyr, ivec2(x, u_row[level] + y), 0).r - ht;
    if (rise <= 0.0) return kMaxCone;
    precise float b = dist / rise;
    return b;
}
void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy) + u_origin;
    int W = u_size.x, H = u_size.y;
    if (t.x >= W || t.y >= H) return;
    int i = t.x, j = t.y;
    float ht = at(i, j);
    float best = kMaxCone;
    for (int cj = j - 1; cj <= j; ++cj)
        for (int ci = i - 1; ci <= i; ++ci) {
            float h00 = at(ci, cj), h10 = at(ci + 1, cj), h01 = at(ci, cj + 1), h11 = at(ci + 1, cj + 1);
            bool fx = ci < i, fy = cj < j;
            float a00 = fx ? (fy ? h11 : h10) : (fy ? h01 : h00);
            float a10 = fx ? (fy ? h01 : h00) : (fy ? h11 : h10);
            float a01 = fx ? (fy ? h10 : h11) : (fy ? h00 : h01);
            float a11 = fx ? (fy ? h00 : h01) : (fy ? h10 : h11);
            precise float a = a10 - a00, b = a01 - a00, c = a00 - a10 - a01 + a11;
            precise float slope = sqrt(a * a + b * b) + max(c, 0.0) * 0.70710678;
            if (slope > 1e-9) {
                precise float r = 1.0 / slope;
                best = min(best, r);
            }
        }
    float sb[64];
    int sl[64], sx[64], sy[64];
    const ivec2 kPeriods[9] = ivec2[9](ivec2(0, 0), ivec2(-1, 0), ivec2(1, 0), ivec2(0, -1), ivec2(0, 1),
                                       ivec2(-1, -1), ivec2(1, -1), ivec2(-1, 1), ivec2(1, 1));
    for (int k = 0; k < (u_mode == 0 ? 9 : 1); ++k) {
        int px = kPeriods[k].x, py = kPeriods[k].y;
        int n = 0;
        float tb = node_bound(u_levels - 1, 0, 0, px, py, i, j, ht);
        if (tb < best) { sb[0] = tb; sl[0] = u_levels - 1; sx[0] = 0; sy[0] = 0; n = 1; }
        while (n > 0) {
            --n;
            float bnd = sb[n];
            int L = sl[n], x = sx[n], y = sy[n];
            if (bnd >= best) continue;
            if (L == 0) {
                int cx = x + px * W, cy = y + py * H;
                if ((cx == i - 1 || cx == i) && (cy == j - 1 || cy == j)) continue;
                best = bnd;
                continue;
            }
            for (int q = 0; q < 4 && n < 64; ++q) {
                int cx = 2 * x + (q & 1), cy = 2 * y + (q >> 1);
                if (cx >= u_lsize[L - 1].x || cy >= u_lsize[L - 1].y) continue;
                float b = node_bound(L - 1, cx, cy, px, py, i, j, ht);
                if (b < best) { sb[n] = b; sl[n] = L - 1; sx[n] = cx; sy[n] = cy; ++n; }
            }
        }
    }
    if (u_mode == 2) {
        precise float edge = min(min(float(i) + 0.5, float(W) - 0.5 - float(i)), min(float(j) + 0.5, float(H) - 0.5 - float(j)));
        precise float top = texelFetch(u_pyr, ivec2(0, u_row[u_levels - 1]), 0).r - ht;
        if (top > 0.0) {
            precise float r = max(edge, 0.0) / top;
            best = min(best, r);
        }
    }
    if (u_mode == 0) best = min(best, float(min(W, H)));
    imageStore(u_out, t, vec4(ht, best, 0.0, 0.0));
}
)";

// The relaxed cone map from the cone map: the CPU baker's walk along 8 directions (given by the CPU, so that
// both use the same cosines).
const char* kRelaxed = R"(
uniform sampler2D u_cone;
uniform sampler2D u_pyr;  // its root: the highest texel (the CPU baker's top)
uniform ivec2 u_root;
layout(rgba32f, binding = 0) uniform writeonly image2D u_out;
uniform vec2 u_dir[8];
uniform ivec2 u_origin;
float surface(float x, float y) {
    float fx = floor(x), fy = floor(y);
    int i = int(fx), j = int(fy);
    precise float u = x - fx, v = y - fy;
    float a = at(i, j), b = at(i + 1, j), c = at(i, j + 1), d = at(i + 1, j + 1);
    precise float r = (a * (1.0 - u) + b * u) * (1.0 - v) + (c * (1.0 - u) + d * u) * v;
    return r;
}
void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy) + u_origin;
    if (t.x >= u_size.x || t.y >= u_size.y) return;
    vec2 cone = texelFetch(u_cone, t, 0).rg;
    float ht = cone.r, conservative = cone.g;
    float top = max(texelFetch(u_pyr, u_root, 0).r, 0.0);
    float worst = 0.0;
    for (int k = 0; k < 8; ++k) {
        float running_min = 1e30;
        for (float l = 1.0; l <= RELIEF_RELAXED_REACH; l += 1.0) {
            precise float reachable = (top - ht) / l;
            if (reachable <= worst) break;
            precise float sx = float(t.x) + l * u_dir[k].x, sy = float(t.y) + l * u_dir[k].y;
            precise float g = (surface(sx, sy) - ht) / l;
            if (g > running_min && g > worst) worst = g;
            running_min = min(running_min, g);
        }
    }
    precise float inv = 1.0 / worst;
    float relaxed = worst > 1e-9 ? min(inv, RELIEF_MAX_CONE) : RELIEF_MAX_CONE;
    imageStore(u_out, t, vec4(ht, conservative, max(relaxed, conservative), 0.0));
}
)";

std::optional<Program> compute_program(const std::string& body, std::string* error) {
  std::string log;
  // The CPU bakers' constants, so that the two cannot drift apart.
  char constants[160];
  std::snprintf(constants, sizeof constants, "#define RELIEF_MAX_DISTANCE %d\n#define RELIEF_MAX_CONE %.1f\n#define RELIEF_RELAXED_REACH %d.0\n",
                kMaxDistance, double(kMaxCone), kRelaxedReach);
  std::string common = kCommon;
  size_t eol = common.find('\n') + 1;  // after #version
  auto cs = compile_shader(GL_COMPUTE_SHADER, common.substr(0, eol) + constants + common.substr(eol) + body, &log);
  if (!cs) {
    if (error) *error = "the driver rejected a bake's compute shader:\n" + log;
    return std::nullopt;
  }
  Program p(glCreateProgram());
  glAttachShader(p.id(), cs->id());
  glLinkProgram(p.id());
  GLint ok = 0;
  glGetProgramiv(p.id(), GL_LINK_STATUS, &ok);
  glDetachShader(p.id(), cs->id());
  if (!ok) {
    char buf[2048] = {0};
    glGetProgramInfoLog(p.id(), sizeof buf, nullptr, buf);
    if (error) *error = std::string("the driver could not link a bake's compute shader:\n") + buf;
    return std::nullopt;
  }
  return p;
}

GLint loc(const Program& p, const char* name) { return glGetUniformLocation(p.id(), name); }

// The height texture's unit during a bake (the bakes' own textures take 0 and 1).
constexpr int kSourceUnit = 2;

// The height map a bake reads: its size and wrap, and the height node's mapping of its texture.
struct Source {
  int W = 0, H = 0, mode = 0;
  int channel = 0;
  bool invert = false;
  float scale = 1.0f, bias = 0.0f;
};

void common_uniforms(const Program& p, const Source& src) {
  glUseProgram(p.id());
  glUniform2i(loc(p, "u_size"), src.W, src.H);
  glUniform1i(loc(p, "u_mode"), src.mode);
  glUniform1i(loc(p, "u_src"), kSourceUnit);
  glUniform1i(loc(p, "u_channel"), src.channel);
  glUniform1i(loc(p, "u_invert"), src.invert ? 1 : 0);
  glUniform1f(loc(p, "u_scale"), src.scale);
  glUniform1f(loc(p, "u_bias"), src.bias);
}

void dispatch2(int w, int h) { glDispatchCompute(GLuint((w + 7) / 8), GLuint((h + 7) / 8), 1); }

// The per-texel searches in tiles, each its own submission: one dispatch over a 4096^2 map could outlast a
// display driver's watchdog.
void dispatch_tiles(const Program& p, int w, int h) {
  constexpr int kTile = 512;
  GLint origin = loc(p, "u_origin");
  for (int y = 0; y < h; y += kTile)
    for (int x = 0; x < w; x += kTile) {
      glUniform2i(origin, x, y);
      dispatch2(std::min(kTile, w - x), std::min(kTile, h - y));
      glFlush();
    }
}

Buffer storage(const void* data, size_t bytes) {
  Buffer b = make_buffer();
  glNamedBufferStorage(b.id(), GLsizeiptr(std::max<size_t>(bytes, 4)), data, 0);
  return b;
}

struct Programs {
  std::optional<Program> base, level, cone, relaxed, top, px, py, pyp;
};

void bake_pyramid(const Programs& prog, const PyramidLayout& lay, const Source& src, Texture* out) {
  const int W = src.W, H = src.H;
  const std::optional<Program>&base = prog.base, &level = prog.level;
  const int levels = lay.levels(), OW = std::max(W, 4), rows = lay.rows();
  *out = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(out->id(), 1, GL_RG32F, OW, rows);
  float zero[2] = {0.0f, 0.0f};
  glClearTexImage(out->id(), 0, GL_RG, GL_FLOAT, zero);
  glBindImageTexture(0, out->id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RG32F);
  common_uniforms(*base, src);
  glUniform1i(loc(*base, "u_row0"), lay.row[0]);
  glUniform1i(loc(*base, "u_levels"), levels);
  dispatch2(W, H);
  common_uniforms(*level, src);
  for (int l = 1; l < levels; ++l) {
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glUniform2i(loc(*level, "u_child"), lay.w[l - 1], lay.h[l - 1]);
    glUniform2i(loc(*level, "u_level"), lay.w[l], lay.h[l]);
    glUniform1i(loc(*level, "u_prev"), lay.row[l - 1]);
    glUniform1i(loc(*level, "u_off"), lay.row[l]);
    dispatch2(lay.w[l], lay.h[l]);
  }
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

void data_texture_params(const Texture& t, bool is3d) {
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  if (is3d) glTextureParameteri(t.id(), GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
}

}  // namespace

bool gpu_bakes_available() {
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  return major > 4 || (major == 4 && minor >= 5);  // compute shaders (4.3), glClearTexImage (4.4), DSA (4.5)
}

bool default_gpu_bakes() {
  const char* e = std::getenv("RELIEF_BAKE");
  std::string mode = e ? e : "";
  if (mode == "cpu") return false;
  if (!gpu_bakes_available()) return false;
  if (mode == "gpu") return true;
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  std::string name = r ? r : "";
  return name.find("llvmpipe") == std::string::npos && name.find("softpipe") == std::string::npos &&
         name.find("SwiftShader") == std::string::npos;
}

// The cone map (and the relaxed one) from the max pyramid `pyr`, into r (two or three channels).
void bake_cone_maps(const Programs& prog, const PyramidLayout& lay, BakeKind::Id kind, const Source& src, const Texture& pyr,
                    GpuBakeResult& r) {
  const int W = src.W, H = src.H;
  const std::optional<Program>& cone = prog.cone;
  Texture ct = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(ct.id(), 1, GL_RG32F, W, H);
  data_texture_params(ct, false);
  common_uniforms(*cone, src);
  const int levels = lay.levels();
  std::vector<GLint> rows(16, 0), sizes(32, 0);
  for (int l = 0; l < levels && l < 16; ++l) rows[l] = lay.row[l], sizes[2 * l] = lay.w[l], sizes[2 * l + 1] = lay.h[l];
  glUniform1i(loc(*cone, "u_levels"), levels);
  glUniform1iv(loc(*cone, "u_row"), 16, rows.data());
  glUniform2iv(loc(*cone, "u_lsize"), 16, sizes.data());
  glUniform1i(loc(*cone, "u_pyr"), 0);
  glBindTextureUnit(0, pyr.id());
  glBindImageTexture(0, ct.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RG32F);
  dispatch_tiles(*cone, W, H);
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
  r.channels = 2;
  if (kind == BakeKind::ConeMap) {
    r.texture = std::move(ct);
  } else {
    const std::optional<Program>& relaxed = prog.relaxed;
    Texture rt = make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(rt.id(), 1, GL_RGBA32F, W, H);
    data_texture_params(rt, false);
    common_uniforms(*relaxed, src);
    GLfloat dirs[16];
    for (int k = 0; k < 8; ++k) {  // as the CPU baker computes them
      float ang = 6.2831853f * k / 8;
      dirs[2 * k] = std::cos(ang);
      dirs[2 * k + 1] = std::sin(ang);
    }
    glUniform2fv(loc(*relaxed, "u_dir"), 8, dirs);
    glUniform2i(loc(*relaxed, "u_root"), 0, lay.row[levels - 1]);
    glUniform1i(loc(*relaxed, "u_cone"), 0);
    glUniform1i(loc(*relaxed, "u_pyr"), 1);
    glBindTextureUnit(0, ct.id());
    glBindTextureUnit(1, pyr.id());
    glBindImageTexture(0, rt.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    dispatch_tiles(*relaxed, W, H);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    r.texture = std::move(rt);
    r.channels = 3;
    glBindTextureUnit(1, 0);
  }
  glBindTextureUnit(0, 0);
}

// The distance volume (float or 8-bit form) from the height texture, into r.
void bake_distance(const Programs& prog, const BakeInfo& info, const Source& src, GpuBakeResult& r) {
  const int W = src.W, H = src.H;
  const int S = BakeKind::clamp_slices(info.slices);
  const std::optional<Program>&top = prog.top, &px = prog.px, &py = info.packed ? prog.pyp : prog.py;
  std::vector<float> bottoms(S);
  for (int k = 0; k < S; ++k) bottoms[k] = float(k) / S;  // as the CPU baker compares
  Buffer bb = storage(bottoms.data(), bottoms.size() * sizeof(float));
  Buffer tb = make_buffer();
  glNamedBufferStorage(tb.id(), GLsizeiptr(size_t(W) * H * sizeof(GLint)), nullptr, 0);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, bb.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, tb.id());
  common_uniforms(*top, src);
  glUniform1i(loc(*top, "u_slices"), S);
  dispatch2(W, H);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  Texture g = make_texture(GL_TEXTURE_3D);
  glTextureStorage3D(g.id(), 1, GL_R8UI, W, H, S);
  glBindImageTexture(0, g.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R8UI);
  common_uniforms(*px, src);
  glUniform1i(loc(*px, "u_slices"), S);
  glDispatchCompute(GLuint((W + 7) / 8), GLuint((H + 7) / 8), GLuint(S));
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
  Texture vol = make_texture(GL_TEXTURE_3D);
  const GLenum format = info.packed ? GL_RGBA8 : GL_R32F;
  const int layers = info.packed ? packed_distance_layers(S) : S + 1;
  glTextureStorage3D(vol.id(), 1, format, W, H, layers);
  data_texture_params(vol, true);
  glBindImageTexture(0, g.id(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_R8UI);
  glBindImageTexture(1, vol.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, info.packed ? GL_RGBA8UI : GL_R32F);
  common_uniforms(*py, src);
  glUniform1i(loc(*py, "u_slices"), S);
  glDispatchCompute(GLuint((W + 7) / 8), GLuint((H + 7) / 8), GLuint(info.packed ? layers - 1 : S));
  glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
  glBindImageTexture(1, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_R32F);
  r.texture = std::move(vol);
  r.depth = info.layers();
  r.packed = info.packed;
  for (int b = 1; b <= 2; ++b) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, b, 0);
}

bool gpu_bake(const BakeInfo& info, const HeightSampler& h, GpuBakeResult* out, std::string* error) {
  return gpu_bake(info, h, 0, out, error);
}

bool gpu_bake(const BakeInfo& info, const HeightSampler& h, GLuint height_texture, GpuBakeResult* out, std::string* error) {
  if (!gpu_bakes_available()) {
    if (error) *error = "the GL context is older than 4.5 (compute shaders and direct state access)";
    return false;
  }
  const BakeKind* bk = find_bake_kind(info.kind);
  if (!bk) {
    if (error) *error = "unknown bake kind " + info.kind + " (" + bake_kind_names() + ")";
    return false;
  }
  const BakeKind::Id kind = bk->id;
  const bool cone = kind == BakeKind::ConeMap || kind == BakeKind::RelaxedCone;
  const int W = h.image->width, H = h.image->height;
  Source src;
  src.W = W;
  src.H = H;
  src.mode = wrap_mode(h.wrap);
  src.channel = std::clamp(std::min(h.channel, h.image->channels - 1), 0, 3);
  src.invert = h.invert;
  src.scale = h.scale;
  src.bias = h.bias;
  errors();  // what other code left queued is not this bake's
  const bool pyramid = bk->needs_pyramid;
  GLint64 max_block = 0;
  glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_block);
  if (!pyramid && GLint64(W) * H * 4 > max_block) {  // the distance volume's column tops
    if (error) *error = "the height map (" + std::to_string(W) + "x" + std::to_string(H) + ") is larger than the device's shader storage block";
    return false;
  }
  // The programs first, timed apart: drivers cache compiled shaders, so a session pays this once or never.
  auto tc = std::chrono::steady_clock::now();
  Programs prog;
  auto need = [&](std::optional<Program>& p, const std::string& body) { return (p = compute_program(body, error)).has_value(); };
  if (pyramid && !(need(prog.base, kPyramidBase) && need(prog.level, kPyramidLevel))) return false;
  if (cone && !need(prog.cone, kCone)) return false;
  if (kind == BakeKind::RelaxedCone && !need(prog.relaxed, kRelaxed)) return false;
  if (!pyramid && !(need(prog.top, kDistanceTop) && need(prog.px, kDistanceX) &&
                    (info.packed ? need(prog.pyp, kDistanceYPacked) : need(prog.py, kDistanceY))))
    return false;
  const PyramidLayout lay = pyramid_layout(W, H);
  if (cone && lay.levels() > 16) {  // the cone program's level arrays
    if (error) *error = "a map of more than 2^15 texels a side";
    return false;
  }
  auto t0 = std::chrono::steady_clock::now();
  // Without the renderer's texture, the image goes up as the renderer would upload it (its own precision).
  Texture own;
  if (!height_texture) {
    own = upload_texture(*h.image, h.wrap);
    height_texture = own.id();
  }
  GpuBakeResult r;
  r.prepare_milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  Query timer = make_query(GL_TIME_ELAPSED);
  glBeginQuery(GL_TIME_ELAPSED, timer.id());
  r.width = W;
  r.height = H;
  glBindTextureUnit(kSourceUnit, height_texture);
  if (pyramid) {
    Texture pyr;
    bake_pyramid(prog, lay, src, &pyr);
    data_texture_params(pyr, false);
    if (kind == BakeKind::MaxPyramid) {
      r.texture = std::move(pyr);
      r.width = std::max(W, 4);
      r.height = lay.rows();
      r.channels = 2;
    } else {
      bake_cone_maps(prog, lay, kind, src, pyr, r);
    }
  } else {
    bake_distance(prog, info, src, r);
  }
  glBindImageTexture(0, 0, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32F);
  glBindTextureUnit(kSourceUnit, 0);
  glUseProgram(0);
  glEndQuery(GL_TIME_ELAPSED);
  r.submit_milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  glFinish();
  r.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  GLuint64 ns = 0;
  glGetQueryObjectui64v(timer.id(), GL_QUERY_RESULT, &ns);
  r.gpu_milliseconds = double(ns) * 1e-6;
  r.compile_milliseconds = std::chrono::duration<double, std::milli>(t0 - tc).count();
  if (std::string e = errors(); !e.empty()) {
    if (error) *error = "GL error while baking " + info.kind + " on the GPU: " + e;
    return false;
  }
  *out = std::move(r);
  return true;
}

Image read_back(const GpuBakeResult& r) {
  if (r.packed) {
    const int S = r.depth - 1;
    std::vector<uint8_t> bytes(size_t(r.width) * r.height * packed_distance_layers(S) * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(r.texture.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(bytes.size()), bytes.data());
    return unpack_distance_volume(bytes, r.width, r.height, S);
  }
  const int stored = r.channels == 3 ? 4 : r.channels;
  const GLenum formats[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
  std::vector<float> px(size_t(r.width) * r.height * r.depth * stored);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glGetTextureImage(r.texture.id(), 0, formats[stored - 1], GL_FLOAT, GLsizei(px.size() * sizeof(float)), px.data());
  Image out(r.width, r.height * r.depth, r.channels);
  for (size_t p = 0; p < size_t(r.width) * r.height * r.depth; ++p)
    for (int c = 0; c < r.channels; ++c) out.pixels[p * r.channels + c] = px[p * stored + c];
  return out;
}

}  // namespace relief::gl
