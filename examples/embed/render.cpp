// Embedding Relief's renderer: draw a material into the caller's own framebuffer (here an offscreen one on a
// headless EGL context; in an engine, whatever framebuffer is bound), with the caller's own image loading.
//   relief-embed-render [MATERIAL.json] [OUT.ppm]
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <relief/core/model/material_io.hpp>
#include <relief/core/util/paths.hpp>
#include <relief/core/model/validate.hpp>
#include <relief/gl/context.hpp>
#include <relief/gl/renderer.hpp>

namespace {

// The engine's image loader. Relief's own (OpenImageIO) is not part of the embedding libraries; this one makes
// the default material's three maps procedurally: round bumps for the height, their normals, and a colour map
// darker in the hollows.
std::optional<relief::Image> load(const std::filesystem::path& p, std::string*) {
  std::string name = p.filename().string();
  auto height = [](float x, float y) { return 0.5f + 0.5f * std::sin(x * 0.3f) * std::sin(y * 0.3f); };
  bool is_height = name.find("height") != std::string::npos, is_normal = name.find("normal") != std::string::npos;
  relief::Image img(128, 128, is_height ? 1 : 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      float h = height(x, y);
      if (is_height) {
        img.at(x, y, 0) = h;
      } else if (is_normal) {
        float dx = (height(x + 1, y) - height(x - 1, y)) * 4.0f, dy = (height(x, y + 1) - height(x, y - 1)) * 4.0f;
        float len = std::sqrt(dx * dx + dy * dy + 1.0f);
        img.at(x, y, 0) = 0.5f - 0.5f * dx / len;
        img.at(x, y, 1) = 0.5f - 0.5f * dy / len;
        img.at(x, y, 2) = 0.5f + 0.5f / len;
      } else {
        for (int c = 0; c < 3; ++c) img.at(x, y, c) = (0.3f + 0.6f * h) * (c == 0 ? 1.0f : c == 1 ? 0.8f : 0.6f);
      }
    }
  return img;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef RELIEF_DATA_DIR
  relief::set_resource_root(RELIEF_DATA_DIR);
#endif
  std::string err;
  auto ctx = relief::gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 4;
  }
  relief::LoadResult r = argc > 1 ? relief::load_material(argv[1]) : relief::load_default_material();
  for (const auto& d : r.diagnostics) std::fprintf(stderr, "%s\n", relief::format(d).c_str());
  if (!r.graph) return 1;
  relief::gl::Renderer renderer(load);
  if (!renderer.set_material(*r.graph, "embedded", &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 5;
  }
  // The caller's framebuffer: RGBA8 colour and a depth buffer.
  const int w = 256, h = 192;
  GLuint fbo = 0, color = 0, depth = 0;
  glCreateFramebuffers(1, &fbo);
  glCreateRenderbuffers(1, &color);
  glCreateRenderbuffers(1, &depth);
  glNamedRenderbufferStorage(color, GL_RGBA8, w, h);
  glNamedRenderbufferStorage(depth, GL_DEPTH_COMPONENT24, w, h);
  glNamedFramebufferRenderbuffer(fbo, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, w, h);
  relief::gl::RenderOptions opt;
  opt.width = w;
  opt.height = h;
  if (!renderer.draw_into(opt, &err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 5;
  }
  std::vector<unsigned char> px(size_t(w) * h * 4);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  size_t covered = 0;
  double sum = 0;
  for (size_t i = 0; i < px.size(); i += 4)
    if (px[i + 3] > 0) {
      ++covered;
      sum += (px[i] + px[i + 1] + px[i + 2]) / 3.0;
    }
  std::printf("rendered %dx%d into the caller's framebuffer: %zu pixels covered, mean grey %.1f\n", w, h, covered,
              covered ? sum / covered : 0.0);
  if (argc > 2) {
    std::FILE* f = std::fopen(argv[2], "wb");
    if (!f) return 3;
    std::fprintf(f, "P6\n%d %d\n255\n", w, h);
    for (int y = h - 1; y >= 0; --y)
      for (int x = 0; x < w; ++x) std::fwrite(&px[(size_t(y) * w + x) * 4], 1, 3, f);
    std::fclose(f);
  }
  glDeleteRenderbuffers(1, &color);
  glDeleteRenderbuffers(1, &depth);
  glDeleteFramebuffers(1, &fbo);
  return covered > 0 ? 0 : 1;
}
