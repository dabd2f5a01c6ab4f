#include "bench/scene_stats.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <cmath>
#include <limits>
#include <sstream>

#include <glm/gtc/type_ptr.hpp>

#include "gl/gl.hpp"
#include "gl/renderer.hpp"
#include "bench/bench.hpp"
#include "core/util/paths.hpp"

namespace relief::bench {

namespace {

const char* kVertex = R"(#version 450 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_tangent;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_proj;
out vec3 v_pos;
out vec3 v_normal;
out vec4 v_tangent;
out vec2 v_uv;
void main() {
  vec4 p = u_model * vec4(a_position, 1.0);
  v_pos = p.xyz;
  v_normal = u_normal_matrix * a_normal;
  v_tangent = vec4(mat3(u_model) * a_tangent.xyz, a_tangent.w);
  v_uv = a_uv;
  gl_Position = u_view_proj * p;
}
)";

// Each pixel's ray, with the frame and view vector the generated main() builds (math.glsl and frame.glsl are
// prepended: the generator's own helpers): the stage's uv, V in tangent space, and the uv's screen derivatives.
const char* kFragment = R"(
in vec3 v_pos;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_uv;
uniform vec3 u_camera_pos;
uniform vec4 u_uv_transform;
layout(location = 0) out vec4 o_uv;
layout(location = 1) out vec4 o_view;
layout(location = 2) out vec4 o_duv;
void main() {
  vec2 uv = v_uv * u_uv_transform.xy + u_uv_transform.zw;
  vec3 N = relief_safe_normalize(v_normal, vec3(0.0, 0.0, 1.0));
  mat3 TBN = relief_tangent_frame(N, v_tangent);
  vec3 V = relief_safe_normalize(u_camera_pos - v_pos, N);
  o_uv = vec4(uv, 1.0, 0.0);
  o_view = vec4(V * TBN, 0.0);
  o_duv = vec4(dFdx(uv), dFdy(uv));
}
)";

bool read_helper(const char* rel, std::string* out, std::string* error) {
  std::ifstream in(resource_dirs().shaders / rel);
  if (!in) {
    if (error) *error = "shader file " + (resource_dirs().shaders / rel).string() + " not found (is --shaders pointing at Relief's shaders/?)";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  *out += ss.str() + "\n";
  return true;
}

// The q-quantile by rounded rank (q (n - 1) rounded), for the statistics' medians and p95s.
double rounded_rank(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

bool scene_pixels(const Scene& scene, const SceneCamera& camera, int w, int h, glm::vec2 texels_per_uv, ScenePixels* out,
                  std::string* error, const UvTransform& uvt) {
  w = std::max(1, w);
  h = std::max(1, h);
  std::string log, fragment = "#version 450 core\n";
  if (!read_helper("common/math.glsl", &fragment, error) || !read_helper("common/frame.glsl", &fragment, error)) return false;
  fragment += kFragment;
  auto vs = gl::compile_shader(GL_VERTEX_SHADER, kVertex, &log);
  auto fs = vs ? gl::compile_shader(GL_FRAGMENT_SHADER, fragment, &log) : std::nullopt;
  auto prog = fs ? gl::link_program(*vs, *fs, &log) : std::nullopt;
  if (!prog) {
    if (error) *error = "the scene's pixel shader did not build: " + log;
    return false;
  }
  gl::Framebuffer fbo = gl::make_framebuffer();
  gl::Renderbuffer depth = gl::make_renderbuffer();
  gl::Renderbuffer color[3] = {gl::make_renderbuffer(), gl::make_renderbuffer(), gl::make_renderbuffer()};
  const GLenum attachments[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
  for (int k = 0; k < 3; ++k) {
    glNamedRenderbufferStorage(color[k].id(), GL_RGBA32F, w, h);
    glNamedFramebufferRenderbuffer(fbo.id(), attachments[k], GL_RENDERBUFFER, color[k].id());
  }
  glNamedRenderbufferStorage(depth.id(), GL_DEPTH_COMPONENT24, w, h);
  glNamedFramebufferRenderbuffer(fbo.id(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.id());
  glNamedFramebufferDrawBuffers(fbo.id(), 3, attachments);
  if (glCheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    if (error) *error = "the scene's pixel framebuffer is incomplete";
    return false;
  }
  std::vector<gl::GpuMesh> meshes;
  for (const auto& m : scene.meshes) meshes.push_back(gl::GpuMesh::upload(m.mesh));
  GLuint p = prog->id();
  glm::mat4 vp = camera.projection(float(w) / float(h)) * camera.view();
  glm::vec3 eye = camera.eye();
  glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
  glProgramUniform3fv(p, glGetUniformLocation(p, "u_camera_pos"), 1, glm::value_ptr(eye));
  glProgramUniform4f(p, glGetUniformLocation(p, "u_uv_transform"), uvt.scale.x, uvt.scale.y, uvt.offset.x, uvt.offset.y);
  GLint lm = glGetUniformLocation(p, "u_model"), ln = glGetUniformLocation(p, "u_normal_matrix");
  glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
  glViewport(0, 0, w, h);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  for (int k = 0; k < 3; ++k) glClearNamedFramebufferfv(fbo.id(), GL_COLOR, k, zero);
  const float far_depth = 1.0f;
  glClearNamedFramebufferfv(fbo.id(), GL_DEPTH, 0, &far_depth);
  glUseProgram(p);
  for (const auto& d : scene.draws) {
    if (d.mesh < 0 || d.mesh >= static_cast<int>(meshes.size())) continue;
    glm::mat3 nmat = glm::transpose(glm::inverse(glm::mat3(d.model)));
    glFrontFace(mirrors(d.model) ? GL_CW : GL_CCW);
    glProgramUniformMatrix4fv(p, lm, 1, GL_FALSE, glm::value_ptr(d.model));
    glProgramUniformMatrix3fv(p, ln, 1, GL_FALSE, glm::value_ptr(nmat));
    meshes[d.mesh].draw();
  }
  glFrontFace(GL_CCW);
  glUseProgram(0);
  std::vector<float> px[3];
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  for (int k = 0; k < 3; ++k) {
    px[k].resize(size_t(w) * h * 4);
    glNamedFramebufferReadBuffer(fbo.id(), attachments[k]);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, px[k].data());
  }
  glNamedFramebufferReadBuffer(fbo.id(), GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  std::string err = gl::errors();
  if (!err.empty()) {
    if (error) *error = "OpenGL reported errors while rasterising the scene: " + err;
    return false;
  }
  ScenePixels r;
  r.width = w;
  r.height = h;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const size_t count = size_t(w) * h;
  r.angle_deg.assign(count, nan);
  r.footprint.assign(count, nan);
  r.stretch.assign(count, nan);
  r.rays.assign(count, PixelRay{});
  r.covered_mask.assign(count, 0);
  for (size_t i = 0; i < count; ++i) {
    if (px[0][4 * i + 2] < 0.5f) continue;
    PixelRay& ray = r.rays[i];
    ray.uv = {px[0][4 * i], px[0][4 * i + 1]};
    ray.view = {px[1][4 * i], px[1][4 * i + 1], px[1][4 * i + 2]};
    ray.dx = {px[2][4 * i], px[2][4 * i + 1]};
    ray.dy = {px[2][4 * i + 2], px[2][4 * i + 3]};
    // The texel coordinates' Jacobian J = diag(texels_per_uv) [dx dy]: its area's root and its larger singular value.
    glm::dvec2 jx = glm::dvec2(ray.dx) * glm::dvec2(texels_per_uv), jy = glm::dvec2(ray.dy) * glm::dvec2(texels_per_uv);
    double det = jx.x * jy.y - jx.y * jy.x, a = glm::dot(jx, jx) + glm::dot(jy, jy);
    r.angle_deg[i] = float(glm::degrees(std::acos(std::clamp(double(ray.view.z), -1.0, 1.0))));
    r.footprint[i] = float(std::sqrt(std::abs(det)));
    r.stretch[i] = float(std::sqrt(0.5 * (a + std::sqrt(std::max(a * a - 4.0 * det * det, 0.0)))));
    r.covered_mask[i] = 1;
    ++r.covered;
  }
  *out = std::move(r);
  return true;
}

SceneStats summarize(const ScenePixels& px, const std::string& camera) {
  SceneStats s;
  s.camera = camera;
  s.width = px.width;
  s.height = px.height;
  s.covered = px.covered;
  s.coverage = px.width * px.height > 0 ? double(px.covered) / (double(px.width) * px.height) : 0.0;
  for (int e = 0; e <= 90; e += 5) s.angle.edges.push_back(e);
  for (int k = -6; k <= 6; ++k) s.footprint.edges.push_back(std::ldexp(1.0, k));
  s.angle.counts.assign(s.angle.edges.size() - 1, 0);
  s.footprint.counts.assign(s.footprint.edges.size() - 1, 0);
  std::vector<float> angles, feet;
  long minified = 0, grazing_magnified = 0;
  for (size_t i = 0; i < px.angle_deg.size(); ++i) {
    float a = px.angle_deg[i], f = px.footprint[i];
    if (!std::isfinite(a) || !std::isfinite(f)) continue;
    angles.push_back(a);
    feet.push_back(f);
    int ab = std::clamp(int(a / 5.0f), 0, int(s.angle.counts.size()) - 1);
    ++s.angle.counts[ab];
    // Octave bins; what lies outside [1/64, 64) goes into the end bins.
    int fb = f > 0.0f ? int(std::floor(std::log2(f))) + 6 : 0;
    ++s.footprint.counts[std::clamp(fb, 0, int(s.footprint.counts.size()) - 1)];
    if (f > 1.0f) ++minified;
    if (a >= 70.0f && f <= 1.0f) ++grazing_magnified;
  }
  double n = std::max<double>(1.0, double(angles.size()));
  for (long c : s.angle.counts) s.angle.fractions.push_back(c / n);
  for (long c : s.footprint.counts) s.footprint.fractions.push_back(c / n);
  s.angle_p50 = rounded_rank(angles, 0.5);
  s.angle_p95 = rounded_rank(angles, 0.95);
  s.footprint_p50 = rounded_rank(feet, 0.5);
  s.footprint_p95 = rounded_rank(feet, 0.95);
  s.minified = angles.empty() ? 0.0 : minified / n;
  s.grazing_magnified = angles.empty() ? 0.0 : grazing_magnified / n;
  return s;
}

bool plot_scene_stats(const std::filesystem::path& png, const std::vector<SceneStats>& all, std::string* error) {
  namespace fs = std::filesystem;
  fs::path scratch = fs::temp_directory_path() / ("relief-scene-plot-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::create_directories(scratch, ec);
  std::string s = "set terminal pngcairo size 1100," + std::to_string(320 * std::max<size_t>(1, all.size())) +
                  " font 'DejaVu Sans,10'\nset output '" + png.string() + "'\nset multiplot layout " +
                  std::to_string(std::max<size_t>(1, all.size())) + ",2\nset style fill solid 0.8\nset boxwidth 0.8 relative\n"
                  "set grid ytics\nset yrange [0:*]\nset ylabel 'covered pixels (%)'\n";
  for (size_t c = 0; c < all.size(); ++c) {
    const SceneStats& st = all[c];
    std::string a = (scratch / ("angle" + std::to_string(c) + ".dat")).string();
    std::string f = (scratch / ("foot" + std::to_string(c) + ".dat")).string();
    {
      std::ofstream o(a);
      for (size_t i = 0; i < st.angle.counts.size(); ++i) o << (st.angle.edges[i] + 2.5) << " " << 100.0 * st.angle.fractions[i] << "\n";
    }
    {
      std::ofstream o(f);
      for (size_t i = 0; i < st.footprint.counts.size(); ++i)
        o << i << " " << 100.0 * st.footprint.fractions[i] << " \"" << (st.footprint.edges[i] < 1 ? "1/" + std::to_string(int(std::lround(1 / st.footprint.edges[i]))) : std::to_string(int(st.footprint.edges[i]))) << "\"\n";
    }
    char title[256];
    std::snprintf(title, sizeof title, "%s: tangent-space view angle (%.0f%% of the image covered)", st.camera.c_str(), 100 * st.coverage);
    s += "set title '" + std::string(title) + "'\nset xlabel 'view angle from the normal (deg)'\nset xrange [0:90]\nset xtics 0,10,90\n"
         "plot '" + a + "' using 1:2 with boxes lc rgb '#4477aa' notitle\n";
    std::snprintf(title, sizeof title, "%s: height-map texels per pixel (%.0f%% minified)", st.camera.c_str(), 100 * st.minified);
    s += "set title '" + std::string(title) + "'\nset xlabel 'texels per pixel (octave starting at)'\nset xrange [-0.5:11.5]\n"
         "plot '" + f + "' using 1:2:xtic(3) with boxes lc rgb '#cc6677' notitle\nset xtics auto\n";
  }
  s += "unset multiplot\n";
  return run_gnuplot(scratch, s, error);
}

}  // namespace relief::bench
