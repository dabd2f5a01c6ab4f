#include "bench/scene_stats.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <cmath>
#include <limits>

#include <glm/gtc/type_ptr.hpp>

#include "gl/gl.hpp"
#include "gl/renderer.hpp"
#include "bench/bench.hpp"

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

// The frame as relief_tangent_frame builds it (shaders/lib), the view as the generated main() does.
const char* kFragment = R"(#version 450 core
in vec3 v_pos;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_uv;
uniform vec3 u_camera_pos;
uniform vec2 u_texels_per_uv;
layout(location = 0) out vec4 o_stats;
void main() {
  vec3 N = normalize(v_normal);
  vec3 t = v_tangent.xyz - N * dot(N, v_tangent.xyz);
  vec3 T = dot(t, t) > 1e-20 ? normalize(t) : normalize(abs(N.z) < 0.999 ? cross(vec3(0, 0, 1), N) : cross(vec3(1, 0, 0), N));
  vec3 B = (v_tangent.w < 0.0 ? -1.0 : 1.0) * cross(N, T);
  vec3 V = normalize(u_camera_pos - v_pos);
  float vz = clamp(dot(V, N), -1.0, 1.0);
  vec2 dx = dFdx(v_uv) * u_texels_per_uv, dy = dFdy(v_uv) * u_texels_per_uv;
  float det = dx.x * dy.y - dx.y * dy.x;
  // J's larger singular value: the footprint's long axis, whichever way it lies on the screen.
  float a = dot(dx, dx) + dot(dy, dy);
  float smax = sqrt(0.5 * (a + sqrt(max(a * a - 4.0 * det * det, 0.0))));
  o_stats = vec4(degrees(acos(vz)), sqrt(abs(det)), smax, 1.0);
}
)";

double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

bool scene_pixels(const Scene& scene, const SceneCamera& camera, int w, int h, glm::vec2 texels_per_uv, ScenePixels* out,
                  std::string* error) {
  w = std::max(1, w);
  h = std::max(1, h);
  std::string log;
  auto vs = gl::compile_shader(GL_VERTEX_SHADER, kVertex, &log);
  auto fs = vs ? gl::compile_shader(GL_FRAGMENT_SHADER, kFragment, &log) : std::nullopt;
  auto prog = fs ? gl::link_program(*vs, *fs, &log) : std::nullopt;
  if (!prog) {
    if (error) *error = "the scene statistics shader did not build: " + log;
    return false;
  }
  gl::Framebuffer fbo = gl::make_framebuffer();
  gl::Renderbuffer color = gl::make_renderbuffer(), depth = gl::make_renderbuffer();
  glNamedRenderbufferStorage(color.id(), GL_RGBA32F, w, h);
  glNamedRenderbufferStorage(depth.id(), GL_DEPTH_COMPONENT24, w, h);
  glNamedFramebufferRenderbuffer(fbo.id(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color.id());
  glNamedFramebufferRenderbuffer(fbo.id(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.id());
  if (glCheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    if (error) *error = "the scene statistics framebuffer is incomplete";
    return false;
  }
  std::vector<gl::GpuMesh> meshes;
  for (const auto& m : scene.meshes) meshes.push_back(gl::GpuMesh::upload(m.mesh));
  GLuint p = prog->id();
  glm::mat4 vp = camera.projection(float(w) / float(h)) * camera.view();
  glm::vec3 eye = camera.eye();
  glProgramUniformMatrix4fv(p, glGetUniformLocation(p, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
  glProgramUniform3fv(p, glGetUniformLocation(p, "u_camera_pos"), 1, glm::value_ptr(eye));
  glProgramUniform2fv(p, glGetUniformLocation(p, "u_texels_per_uv"), 1, glm::value_ptr(texels_per_uv));
  GLint lm = glGetUniformLocation(p, "u_model"), ln = glGetUniformLocation(p, "u_normal_matrix");
  glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
  glViewport(0, 0, w, h);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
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
  std::vector<float> px(size_t(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, px.data());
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
  r.angle_deg.assign(size_t(w) * h, nan);
  r.footprint.assign(size_t(w) * h, nan);
  r.stretch.assign(size_t(w) * h, nan);
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    if (px[4 * i + 3] < 0.5f) continue;
    r.angle_deg[i] = px[4 * i];
    r.footprint[i] = px[4 * i + 1];
    r.stretch[i] = px[4 * i + 2];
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
  s.angle_p50 = percentile(angles, 0.5);
  s.angle_p95 = percentile(angles, 0.95);
  s.footprint_p50 = percentile(feet, 0.5);
  s.footprint_p95 = percentile(feet, 0.95);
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
