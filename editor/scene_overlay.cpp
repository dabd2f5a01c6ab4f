#include "editor/scene_overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "bench/bench.hpp"
#include "bench/scene_fit.hpp"
#include "editor/state.hpp"
#include "editor/ui.hpp"
#include "gl/renderer.hpp"

namespace relief::editor {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxWidth = 320;  // the overlay's pixels across: a trace of the view takes well under a second on llvmpipe

// The view's identity: the camera's matrices, its field of view and planes, the size.
std::string view_key(const SceneCamera& c, int w, int h) {
  std::string k(reinterpret_cast<const char*>(&c.world), sizeof c.world);
  float more[3] = {c.yfov, c.znear, c.zfar.value_or(-1.0f)};
  k.append(reinterpret_cast<const char*>(more), sizeof more);
  return k + std::to_string(w) + "x" + std::to_string(h);
}

// RGB floats to an RGBA8 texture; alpha 0 where no triangle covers the pixel (the preview shows through there).
void upload(gl::Texture* tex, int* tw, int* th, const Image& img, const std::vector<unsigned char>& covered) {
  if (!*tex || *tw != img.width || *th != img.height) {
    *tex = gl::make_texture(GL_TEXTURE_2D);
    glTextureStorage2D(tex->id(), 1, GL_RGBA8, img.width, img.height);
    glTextureParameteri(tex->id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(tex->id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    *tw = img.width;
    *th = img.height;
  }
  std::vector<unsigned char> px(size_t(img.width) * img.height * 4);
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i) {
    for (int k = 0; k < 3; ++k) px[4 * i + k] = (unsigned char)std::lround(std::clamp(img.pixels[3 * i + k], 0.0f, 1.0f) * 255.0f);
    px[4 * i + 3] = i < covered.size() && covered[i] ? 255 : 0;
  }
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(tex->id(), 0, 0, 0, img.width, img.height, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
}

ImU32 col(glm::vec3 c, int alpha = 255) {
  return IM_COL32(int(c.r * 255), int(c.g * 255), int(c.b * 255), alpha);
}

}  // namespace

SceneOverlay::SceneOverlay(gl::ImageLoader loader) : loader_(std::move(loader)) {}
SceneOverlay::~SceneOverlay() = default;

const Image* SceneOverlay::height(const fs::path& path, std::string* error) {
  std::error_code ec;
  auto t = fs::last_write_time(path, ec);
  long long stamp = ec ? 0 : (long long)t.time_since_epoch().count();
  auto it = heights_.find(path.string());
  if (it != heights_.end() && it->second.first == stamp) return &it->second.second;
  auto img = loader_(path, error);
  if (!img) return nullptr;
  heights_[path.string()] = {stamp, std::move(*img)};
  return &heights_[path.string()].second;
}

void SceneOverlay::update(const Document& doc, int build, const Scene& scene, const SceneCamera& camera, int preview_w,
                          int preview_h, double settle_s) {
  if (mode == Mode::Off || preview_w < 1 || preview_h < 1) return;
  int w = std::min(kMaxWidth, preview_w);
  int h = std::max(1, int(std::lround(double(w) * preview_h / preview_w)));
  const std::string stage_key = std::to_string(doc.revision()) + "/" + std::to_string(build);
  current_key_ = stage_key + "|" + std::to_string(scene.id) + "|" + view_key(camera, w, h);
  if (current_key_ == key_) return;
  if (current_key_ != pending_key_) {
    pending_key_ = current_key_;
    pending_since_ = now_s();
  }
  if (now_s() - pending_since_ < settle_s) return;
  key_ = current_key_;  // also when it fails: not again every frame
  KeepFramebuffer keep;  // the tracer's framebuffer and viewport are not the frame's
  double t0 = now_s();
  if (!compute(doc, stage_key, scene, camera, w, h)) trace_ = {};
  last_ms_ = (now_s() - t0) * 1e3;
}

bool SceneOverlay::compute(const Document& doc, const std::string& stage_key, const Scene& scene, const SceneCamera& camera, int w,
                           int h) {
  error_.clear();
  const Graph& g = doc.graph();
  bench::MaterialStage ms;
  std::string err;
  if (!bench::find_material_stage(g, -1, &ms, &err)) {
    error_ = err;
    return false;
  }
  if (!ms.uv_problem.empty()) {
    error_ = ms.uv_problem;
    return false;
  }
  const Image* img = height(g.resolve(ms.texture), &err);
  if (!img) {
    error_ = err;
    return false;
  }
  if (!tracer_) tracer_ = std::make_unique<gl::Tracer>(loader_);
  if (stage_key != stage_key_) {
    stage_key_.clear();
    if (!tracer_->set_stage(ms.graph, ms.stage, "overlay", &err, false, true)) {
      error_ = "the stage did not build: " + err.substr(0, err.find('\n'));
      return false;
    }
    stage_key_ = stage_key;
  }
  bench::SceneView v;
  bench::SceneTrace t;
  if (!bench::scene_view(scene, camera, w, h, ms, *img, &v, &err) || !bench::trace_scene(*tracer_, ms, ms.sampler(*img), v.px, &t, &err)) {
    error_ = err;
    return false;
  }
  // Which branch each pixel takes: a dispatch's own rule; a single stage is one branch.
  const Node* sn = ms.graph.find(ms.stage);
  std::vector<Branch> branches;
  if (sn && !sn->branches.empty()) branches = sn->branches;
  else branches.push_back(Branch{std::numeric_limits<double>::quiet_NaN(), sn ? sn->type : "", {}, std::numeric_limits<double>::quiet_NaN()});
  labels_.clear();
  for (const auto& b : branches) {
    std::string l = bench::Setting{b.method, b.params}.label();
    char cond[96] = "";
    if (std::isfinite(b.min_texels)) std::snprintf(cond, sizeof cond, " (>= %g texels/px)", b.min_texels);
    if (std::isfinite(b.max_angle)) std::snprintf(cond + std::strlen(cond), sizeof cond - std::strlen(cond), " (<= %g deg)", b.max_angle);
    labels_.push_back(l + cond);
  }
  Image branch_img;
  bench::branch_map(branches, v.px, &branch_img, &shares_);
  upload(&branch_tex_, &tex_w_, &tex_h_, branch_img, v.px.covered_mask);
  upload(&error_tex_, &err_w_, &err_h_, bench::error_image(t), v.px.covered_mask);
  trace_ = std::move(t);
  trace_.hits = {};
  trace_.exact = {};
  stage_type_ = sn ? sn->type : "";
  ++traced_;
  return true;
}

void SceneOverlay::draw(ImDrawList* dl, ImVec2 p, ImVec2 size) const {
  if (mode == Mode::Off) return;
  bool fresh = key_ == current_key_;
  float line = ImGui::GetTextLineHeightWithSpacing();
  auto text = [&](ImVec2 at, ImU32 c, const std::string& s) {
    ImVec2 sz = ImGui::CalcTextSize(s.c_str());
    dl->AddRectFilled(at - ImVec2(3, 1), at + sz + ImVec2(3, 1), IM_COL32(0, 0, 0, 170));
    dl->AddText(at, c, s.c_str());
  };
  if (!error_.empty()) {
    text(ImVec2(p.x + 6, p.y + size.y - line - 4), IM_COL32(250, 120, 110, 255), "overlay: " + error_.substr(0, error_.find('\n')));
    return;
  }
  if (traced_ == 0) {
    text(ImVec2(p.x + 6, p.y + size.y - line - 4), IM_COL32(230, 230, 230, 255), "overlay: tracing the view...");
    return;
  }
  const gl::Texture& tex = mode == Mode::Branch ? branch_tex_ : error_tex_;
  // Row 0 at the bottom, as the preview's image.
  dl->AddImage((ImTextureID)(intptr_t)tex.id(), p, p + size, ImVec2(0, 1), ImVec2(1, 0), IM_COL32(255, 255, 255, fresh ? 200 : 90));
  std::vector<std::pair<std::string, ImU32>> rows;
  char buf[256];
  const ImU32 white = IM_COL32(230, 230, 230, 255);
  if (mode == Mode::Branch) {
    rows.push_back({"branch per pixel (the dispatch's own rule):", white});
    for (size_t b = 0; b < labels_.size(); ++b) {
      std::snprintf(buf, sizeof buf, "  %s: %.1f%% of the pixels", labels_[b].c_str(), b < shares_.size() ? 100 * shares_[b] : 0.0);
      rows.push_back({buf, col(bench::branch_color(b))});
    }
  } else {
    const bench::Metrics& m = trace_.metrics;
    rows.push_back({"hit error in screen pixels (" + stage_type_ + " vs exact; blue 0.01, green 0.1, yellow 1, red 10):", white});
    std::snprintf(buf, sizeof buf, "  mean %.3f, p95 %.3f, p99 %.3f, max %.3f px over %ld pixels", m.mean_px, m.p95_px, m.p99_px,
                  m.max_px, trace_.covered - trace_.behind - trace_.flat);
    rows.push_back({buf, white});
    std::snprintf(buf, sizeof buf, "  hidden surface %ld px (magenta), no hit %ld px (cyan), non-finite %ld px (white)", trace_.hidden,
                  trace_.no_hit, trace_.non_finite);
    rows.push_back({buf, white});
  }
  if (!fresh) rows.push_back({"(stale: traced again when the view stops)", IM_COL32(250, 200, 120, 255)});
  float y = p.y + size.y - 4 - line * float(rows.size());
  for (const auto& [s, c] : rows) {
    text(ImVec2(p.x + 6, y), c, s);
    y += line;
  }
}

}  // namespace relief::editor
