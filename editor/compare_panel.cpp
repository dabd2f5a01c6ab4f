#include "editor/compare_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "core/truth/ground_truth.hpp"
#include "core/model/registry.hpp"
#include "core/model/validate.hpp"
#include "io/image_io.hpp"

namespace fs = std::filesystem;

namespace relief::editor {

glm::vec3 ComparePanel::view_vector() const {
  return glm::vec3(relief::view_vector(view_.camera.view_angle_deg, view_.camera.azimuth_deg));
}

int ComparePanel::measured_stage() const {
  const Graph& g = doc_.graph();
  auto is_parallax = [&](int id) {
    const Node* n = g.find(id);
    const NodeType* t = n ? Registry::instance().find(n->type) : nullptr;
    return t && t->displaces() && g.link_into({id, "field"});
  };
  if (selected_.size() == 1 && is_parallax(*selected_.begin())) return *selected_.begin();
  for (int id : reachable_post_order(g))
    if (is_parallax(id)) return id;
  return -1;
}

void ComparePanel::prepare_b(int stage) {
  std::string key = std::to_string(doc_.revision()) + ":" + method_b + ":" + std::to_string(stage);
  if (key == built_b_for_) return;
  built_b_for_ = key;
  Graph b = doc_.graph();
  swap_node_type(b, stage, method_b);
  std::string err;
  if (!renderers_.compare->set_material(b, "compare", &err)) log_.status("compare (" + method_b + "): " + err, true);
}

bool ComparePanel::measure(Measure& m, const Graph& graph, int stage, bool with_error, int n) {
  // The stage alone over the unit square, as the ground truth sees it (bench::probe_graph, the probe every
  // measurement shares): what feeds its uv and view inputs (texture coordinates with tiling, say) is left out.
  Graph g = bench::probe_graph(graph, stage);
  m.ok = false;
  m.error.clear();
  m.stage = stage;
  const Node* node = g.find(stage);
  if (!node) {
    m.error = "no parallax stage";
    return false;
  }
  m.method = node->type;
  if (const NodeType* t = Registry::instance().find(node->type); t && t->family == Family::Displacement) {
    m.error = "the rasterized reference: real geometry, no per-ray trace to measure";
    return false;
  }
  gl::Tracer tracer(renderers_.loader);
  std::string err;
  if (!tracer.set_stage(g, stage, doc_.path().string(), &err)) {
    m.error = err;
    return false;
  }
  glm::vec3 V = view_vector();
  m.rays = n;
  m.view_angle = view_.camera.view_angle_deg;
  m.azimuth = view_.camera.azimuth_deg;
  // The probe: the height field, depth and reference plane the ground truth reads, as `relief trace` finds them.
  bench::MaterialStage probe;
  const bool probed = bench::find_material_stage(graph, stage, &probe, &err);
  const Image* height = nullptr;
  if (probed) {
    fs::path path = probe.graph.resolve(probe.texture);
    auto it = height_images_.find(path.string());
    if (it == height_images_.end()) {
      std::string load_err;
      if (auto img = load_image(path, &load_err)) it = height_images_.emplace(path.string(), std::move(*img)).first;
      else err = load_err;
    }
    if (it != height_images_.end()) height = &it->second;
  }
  if (!with_error) {
    // The fetches of rays that stand for the bench frame's pixels, as the measured pane's do (a tolerance in pixels
    // and footprint branches read that footprint); without a height map to size it, no footprint.
    if (height) {
      glm::dmat2 fp = bench::plane_footprint(probe.sampler(*height), glm::dvec3(V), probe.texel_density);
      tracer.set_footprint(glm::vec2(fp[0]), glm::vec2(fp[1]));
    }
    Image hits;
    if (!tracer.run(n, V, &hits, &err)) {
      m.error = err;
      return false;
    }
    double fetches = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) fetches += hits.at(i, j, 3);
    m.fetches = fetches / (double(n) * n);
    m.ok = true;
    return true;
  }
  if (!probed) {
    m.error = bench::height_of_stage(g, stage, &probe.height_node, &probe.texture)
                  ? err : "the stage's height field has no texture to compare against";
    return false;
  }
  if (!height) {
    m.error = err;
    return false;
  }
  HeightSampler hs = probe.sampler(*height);
  bench::Measurement mm;
  if (!bench::measure(tracer, probe, hs, n, glm::dvec3(V), &mm, &err)) {
    m.error = err;
    return false;
  }
  m.metrics = mm.metrics;
  m.fetches = mm.metrics.fetches;
  m.ok = true;
  Image heat(n, n, 3);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double e = mm.error[size_t(j) * n + i];
      bench::heat_color(std::isfinite(e) ? e : 1e3, &heat.at(i, j, 0));
    }
  m.heat = gl::upload_texture(heat, "clamp");
  glTextureParameteri(m.heat.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return true;
}

void ComparePanel::update() {
  int stage = measured_stage();
  if (on && !Registry::instance().find(method_b)) {
    // No method B yet (or it was a user stage that went away): the first other parallax stage of the registry.
    const Node* n = stage >= 0 ? doc_.graph().find(stage) : nullptr;
    for (const NodeType* t : Registry::instance().of_family(Family::Parallax))
      if ((!n || t->id != n->type) && t->single_stage()) {
        method_b = t->id;
        break;
      }
  }
  glm::vec3 V = view_vector();
  double t = ImGui::GetTime();
  // Measuring compiles a trace program and runs the exact intersection: wait until edits and camera moves
  // have settled, so that it never delays a frame while the user drags or a reload is due.
  std::string state = std::to_string(doc_.revision()) + ":" + std::to_string(build_.builds) + ":" + std::to_string(stage) + ":" +
                      std::to_string(V.x) + "," + std::to_string(V.y) + ":" + (on ? method_b : "");
  if (state != measure_state_seen_) {
    measure_state_seen_ = state;
    last_measure_time_ = t;
  }
  measure_due_ = state != measure_state_done_ && stage >= 0 && build_.error.empty();
  if (!measure_due_ || t - last_measure_time_ < 0.3) return;
  measure_due_ = false;
  measure_state_done_ = state;
  ++measurements_;  // the editor draws on for a moment after (App::wants_frame), so no frame of the old figures stays
  measure(fetch_measure_, doc_.graph(), stage, false, 32);
  if (on) {
    Graph b = doc_.graph();
    swap_node_type(b, stage, method_b);
    measure(heat_a_, doc_.graph(), stage, true, 64);
    measure(heat_b_, b, stage, true, 64);
  }
}

void ComparePanel::draw_heatmaps() {
  float side = std::max(40.0f, std::min(140.0f, ImGui::GetContentRegionAvail().y - 4));
  auto one = [&](const Measure& m) {
    ImGui::BeginGroup();
    if (m.heat) ImGui::Image((ImTextureID)(intptr_t)m.heat.id(), ImVec2(side, side), ImVec2(0, 1), ImVec2(1, 0));
    ImGui::EndGroup();
    ImGui::SameLine();
    ImGui::BeginGroup();
    ImGui::Text("%s vs exact", m.method.c_str());
    // Figures from before the last edit, view change or rebuild are marked until they are measured again.
    bool stale = measure_state_seen_ != measure_state_done_;
    if (stale) ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "stale: measuring once the edit settles");
    if (!m.ok && !m.error.empty()) ImGui::TextColored(ImVec4(1, 0.5f, 0.5f, 1), "%s", m.error.substr(0, 80).c_str());
    else {
      ImGui::Text("mean %.3f  p95 %.3f", m.metrics.mean, m.metrics.p95);
      ImGui::Text("max %.2f texels", m.metrics.max);
      ImGui::Text("hidden surface %.1f%%  no hit %.1f%%", 100.0 * m.metrics.wrong_surface, 100.0 * m.metrics.no_hit);
      ImGui::Text("%.1f fetches/pixel", m.metrics.fetches);
    }
    ImGui::EndGroup();
  };
  one(heat_a_);
  ImGui::SameLine(0, 24);
  one(heat_b_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("hit-uv error per entry point, 64x64 rays at the preview's view angle\nblue 0.01 texel, green 0.1, yellow 1, red 10");
}

}  // namespace relief::editor
