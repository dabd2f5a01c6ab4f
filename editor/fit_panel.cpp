#include "editor/fit_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gl/gl.hpp"
#include "io/image_io.hpp"

namespace relief::editor {

namespace fs = std::filesystem;

namespace {

bool software_device() {
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  std::string s = r ? r : "";
  return s.find("llvmpipe") != std::string::npos || s.find("softpipe") != std::string::npos;
}

// A setting's place on the plot: its mean cost over the range and its worst p99 there (over the budget where it
// gave up early: the worst it measured).
struct Point {
  double cost = 0, p99 = 0;
  std::string label;
  bool front = false, chosen = false;
};

}  // namespace

bool FitPanel::start(double min_angle, double max_angle, double budget, bool quick, bool by_fetches,
                     const std::vector<std::string>& methods) {
  cancel();
  min_angle_ = float(min_angle);
  max_angle_ = float(max_angle);
  budget_ = float(budget);
  quick_ = quick;
  by_fetches_ = by_fetches;
  const Graph& g = doc_.graph();
  bench::MaterialStage ms;
  std::string err;
  if (!bench::find_material_stage(g, -1, &ms, &err)) {
    error_ = err;
    log_.status("Fit: " + err, true);
    return false;
  }
  auto img = load_image(g.resolve(ms.texture), &err);
  if (!img) {
    error_ = err;
    log_.status("Fit: " + err, true);
    return false;
  }
  bench::FitOptions o = quick ? bench::first_pass_fit_options() : bench::FitOptions{};
  o.min_angle = min_angle;
  o.max_angle = max_angle;
  o.budget = budget;
  o.cost_by_fetches = by_fetches;
  o.methods = methods;
  o.timing.software = software_device();
  if (o.timing.software && !quick) o.timing.width = 640, o.timing.height = 360, o.timing.warmup = 3, o.timing.frames = 9;
  stage_ = ms.stage;
  fit_ = std::make_unique<bench::Fitter>(g, ms, *img, [](const fs::path& p, std::string* e) { return load_image(p, e); }, o);
  started_ = now_s();
  last_update_end_ = 0;
  busy_at_start_ = 0;
  wall_per_busy_ = 1.5;
  estimate_logged_ = false;
  open = true;
  log_.print("fit: started on node " + std::to_string(stage_) + " (" + std::to_string(fit_->result().candidates.size()) +
             " settings, " + std::to_string(fit_->result().angles.size()) + " angles)");
  return true;
}

void FitPanel::cancel() {
  fit_.reset();
  error_.clear();
}

void FitPanel::update() {
  if (!running()) return;
  // The fit's steps share the time with the editor's frames: each frame gives them twice what the frame itself
  // took (between 30 and 250 ms), so the fit runs at about two thirds of its own speed and the editor still answers.
  double t0 = now_s();
  double frame = last_update_end_ > 0 ? t0 - last_update_end_ : 0.03;
  double until = t0 + std::clamp(2 * frame, 0.03, 0.25);
  GLint fbo = 0, viewport[4];
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &fbo);
  glGetIntegerv(GL_VIEWPORT, viewport);
  while (running() && now_s() < until)
    if (!fit_->step(&error_)) {
      log_.status("Fit: " + error_, true);
      log_.print("fit: failed: " + error_);
      break;
    }
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(fbo));
  glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
  last_update_end_ = now_s();
  // How the editor's wall time compares with the fit's own (its frames take the rest).
  double wall = now_s() - started_, busy = fit_->elapsed_s() - busy_at_start_;
  if (busy > 0.5) wall_per_busy_ = std::max(1.0, wall / busy);
  char buf[160];
  if (!estimate_logged_ && fit_->estimate_ready()) {
    std::snprintf(buf, sizeof buf, "fit: estimated %.0f s in all (%.0f s so far)", now_s() - started_ + wall_left(),
                  now_s() - started_);
    log_.print(buf);
    estimate_logged_ = true;
  }
  if (finished()) {
    const auto& r = fit_->result();
    std::snprintf(buf, sizeof buf, "fit: done in %.1f s, %zu band(s), mean cost %.2f%s", now_s() - started_, r.bands.size(), r.cost,
                  r.fully_checked ? ", fully checked" : ", checked quickly");
    log_.print(buf);
    log_.print(fit_->report());
    log_.status(r.fully_checked ? "Fit done: Apply puts the choice in the material"
                                : "Fit done (first pass): Apply puts the choice in the material; Full check checks it every degree");
  }
}

double FitPanel::wall_left() const {
  if (!fit_) return 0;
  return fit_->remaining_s() * wall_per_busy_;
}

bool FitPanel::check_fully() {
  if (!fit_ || !fit_->check_fully()) return false;
  started_ = now_s();
  busy_at_start_ = fit_->elapsed_s();
  last_update_end_ = 0;
  estimate_logged_ = true;  // the check's estimate is on its button
  char buf[128];
  std::snprintf(buf, sizeof buf, "fit: full check started (about %.0f s)", fit_->remaining_s() * wall_per_busy_);
  log_.print(buf);
  return true;
}

bool FitPanel::apply() {
  if (!finished()) return false;
  Graph fitted = fit_->fitted();
  const Node* from = fitted.find(stage_);
  Graph g = doc_.graph();
  Node* to = g.find(stage_);
  if (!from || !to) {
    log_.status("Fit: the fitted node is gone from the material", true);
    return false;
  }
  // Only the stage changes, also when other edits came in since the fit began.
  to->type = from->type;
  to->params = from->params;
  to->branches = from->branches;
  drop_links_into_missing_inputs(g, stage_);
  std::string type = from->type;
  doc_.replace(std::move(g), "apply fit");
  log_.print("fit: applied to node " + std::to_string(stage_) + " (" + type + ")");
  log_.status("Fit applied (Ctrl+Z undoes it)");
  return true;
}

void FitPanel::draw() {
  if (!open) return;
  ImGui::SetNextWindowSize(ImVec2(620, 600), ImGuiCond_Appearing);
  ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x - 640, 40), ImGuiCond_Appearing);
  if (!ImGui::Begin("Fit to my scene", &open)) {
    ImGui::End();
    return;
  }
  ImGui::TextWrapped("The cheapest stage, or per-pixel dispatch by view angle, whose p99 hit error stays within the "
                     "budget at every view angle of the range, measured on this material's height field on this device.");
  ImGui::SetNextItemWidth(200);
  ImGui::DragFloatRange2("view angles (deg)", &min_angle_, &max_angle_, 0.5f, 0.0f, 89.0f, "%.0f", "%.0f",
                         ImGuiSliderFlags_AlwaysClamp);
  ImGui::SetNextItemWidth(120);
  ImGui::InputFloat("budget (texels, p99)", &budget_, 0.05f, 0.5f, "%.3f");
  budget_ = std::clamp(budget_, 1e-3f, 1e4f);
  ImGui::Checkbox("quick first pass", &quick_);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("every 2 deg, a 32x32 grid, 4 azimuths, a small cost frame and a quick check (under a minute on\n"
                      "llvmpipe for a 512x512 map); the full check is a second step. Off: relief fit's full sampling.");
  ImGui::SameLine();
  ImGui::Checkbox("cost = fetches", &by_fetches_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("cheapest by height fetches per pixel instead of timed frames");
  bool busy = running();
  ImGui::BeginDisabled(busy || max_angle_ <= min_angle_);
  if (ImGui::Button("Measure")) start(min_angle_, max_angle_, budget_, quick_, by_fetches_);
  ImGui::EndDisabled();
  if (busy) {
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) cancel();
  }
  if (fit_) {
    char overlay[200];
    double left = wall_left();
    if (running() && fit_->estimate_ready())
      std::snprintf(overlay, sizeof overlay, "%.0f%%  %s  (about %.0f s left)", 100 * fit_->progress(), fit_->status().c_str(), left);
    else
      std::snprintf(overlay, sizeof overlay, "%.0f%%  %s", 100 * fit_->progress(), fit_->status().c_str());
    // A dark fill under white text (ImGui's default fill is yellow, on which white cannot be read).
    ImGui::PushStyleColor(ImGuiCol_PlotHistogram, ImVec4(0.18f, 0.42f, 0.70f, 1.0f));
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 1, 1, 1));
    ImGui::ProgressBar(float(fit_->progress()), ImVec2(-1, 0), overlay);
    ImGui::PopStyleColor(2);
  }
  if (!error_.empty()) ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", error_.c_str());
  if (finished()) {
    const auto& r = fit_->result();
    for (const auto& b : r.bands)
      ImGui::Text("%5.1f-%5.1f deg: %s  (%.2f%s, p99 %.3f)", b.lo, b.hi, r.candidates[b.candidate].setting.label().c_str(),
                  b.cost, fit_->options().cost_by_fetches ? " fetches" : "x", b.worst_p99);
    if (r.single >= 0)
      ImGui::TextDisabled("one setting for the whole range: %s, %.2f%s", r.candidates[r.single].setting.label().c_str(),
                          r.single_cost, fit_->options().cost_by_fetches ? " fetches" : "x");
    if (ImGui::Button("Apply")) apply();
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("replace the material's stage with the choice (one undo step)");
    if (!r.fully_checked) {
      ImGui::SameLine();
      char label[96];
      std::snprintf(label, sizeof label, "Full check (about %.0f s)", fit_->full_check_estimate_s() * wall_per_busy_);
      if (ImGui::Button(label)) check_fully();
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("the first pass checked halfway between its angles at its own azimuths; the full check traces the\n"
                          "fitted material every degree, at twice the azimuths, with a finer grid, and fits again if it misses");
    } else {
      ImGui::SameLine();
      ImGui::TextDisabled("fully checked");
    }
  }
  if (fit_ && (finished() || fit_->result().bands.empty())) draw_plot(ImGui::GetContentRegionAvail().x, 260);
  if (finished() && ImGui::CollapsingHeader("Report")) {
    std::string rep = fit_->report();
    ImGui::InputTextMultiline("##report", rep.data(), rep.size() + 1, ImVec2(-1, 220), ImGuiInputTextFlags_ReadOnly);
  }
  ImGui::End();
}

void FitPanel::draw_plot(float width, float height) {
  if (!finished()) return;
  const auto& r = fit_->result();
  std::vector<Point> pts;
  for (size_t c = 0; c < r.candidates.size(); ++c) {
    const auto& cand = r.candidates[c];
    if (!cand.any_ok() || !cand.ruled_out.empty()) continue;  // not timed: listed in the report
    Point p;
    int timed = 0;
    for (size_t k = 0; k < r.angles.size(); ++k) {
      if (cand.cost[k] > 0) p.cost += cand.cost[k], ++timed;
      if (cand.measured[k]) p.p99 = std::max(p.p99, cand.at[k].p99);
      else p.p99 = std::max(p.p99, 10.0 * fit_->options().budget);  // gave up: over the budget
    }
    if (!timed) continue;
    p.cost /= timed;
    p.label = cand.setting.label();
    pts.push_back(p);
  }
  std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) { return a.cost < b.cost; });
  double best = 1e300;
  for (auto& p : pts)
    if (p.p99 < best) p.front = true, best = p.p99;
  Point fit_pt;
  fit_pt.cost = r.cost;
  for (const auto& b : r.bands) fit_pt.p99 = std::max(fit_pt.p99, b.worst_p99);
  fit_pt.label = r.bands.size() > 1 ? "fitted dispatch" : "fitted";
  fit_pt.chosen = true;
  if (pts.empty()) return;
  double xmin = 1e300, xmax = 0, ylo = 1e-3, yhi = fit_->options().budget * 2;
  for (const auto& p : pts) xmin = std::min(xmin, p.cost), xmax = std::max(xmax, p.cost), yhi = std::max(yhi, p.p99);
  xmin = std::min(xmin, fit_pt.cost) * 0.9;
  xmax = std::max(xmax, fit_pt.cost) * 1.05;
  ImGui::Text("This material on this device: cost against worst p99 over %g-%g deg (Pareto front joined)",
              fit_->options().min_angle, fit_->options().max_angle);
  ImVec2 o = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  float left = 46, bottom = 22;
  ImVec2 a(o.x + left, o.y), b(o.x + width - 8, o.y + height - bottom);
  dl->AddRectFilled(a, b, IM_COL32(24, 26, 32, 255));
  dl->AddRect(a, b, IM_COL32(90, 90, 100, 255));
  auto X = [&](double c) { return float(a.x + (c - xmin) / std::max(xmax - xmin, 1e-9) * (b.x - a.x)); };
  auto Y = [&](double e) {
    double t = (std::log10(std::max(e, ylo)) - std::log10(ylo)) / (std::log10(yhi) - std::log10(ylo));
    return float(b.y - t * (b.y - a.y));
  };
  // Axes: decades of error, the budget line.
  for (double d = ylo; d <= yhi * 1.001; d *= 10) {
    dl->AddLine(ImVec2(a.x, Y(d)), ImVec2(b.x, Y(d)), IM_COL32(50, 52, 60, 255));
    char t[32];
    std::snprintf(t, sizeof t, "%g", d);
    dl->AddText(ImVec2(o.x + 2, Y(d) - 7), IM_COL32(150, 150, 160, 255), t);
  }
  double budget = fit_->options().budget;
  dl->AddLine(ImVec2(a.x, Y(budget)), ImVec2(b.x, Y(budget)), IM_COL32(220, 180, 60, 200), 1.5f);
  dl->AddText(ImVec2(b.x - 60, Y(budget) - 15), IM_COL32(220, 180, 60, 255), "budget");
  for (int i = 0; i <= 4; ++i) {
    double c = xmin + (xmax - xmin) * i / 4.0;
    char t[32];
    std::snprintf(t, sizeof t, fit_->options().cost_by_fetches ? "%.0f" : "%.1fx", c);
    float w = ImGui::CalcTextSize(t).x;
    dl->AddText(ImVec2(std::clamp(X(c) - w / 2, a.x, b.x - w), b.y + 4), IM_COL32(150, 150, 160, 255), t);
  }
  // The front, then every point, then labels that do not overlap one another.
  ImVec2 prev(-1, -1);
  for (const auto& p : pts) {
    if (!p.front) continue;
    ImVec2 q(X(p.cost), Y(p.p99));
    if (prev.x >= 0) dl->AddLine(prev, q, IM_COL32(200, 70, 60, 255), 2);
    prev = q;
  }
  for (const auto& p : pts)
    dl->AddCircleFilled(ImVec2(X(p.cost), Y(p.p99)), p.front ? 4.5f : 3.0f,
                        p.front ? IM_COL32(220, 80, 70, 255) : IM_COL32(90, 120, 200, 255));
  ImVec2 f(X(fit_pt.cost), Y(fit_pt.p99));
  dl->AddNgonFilled(f, 8, IM_COL32(80, 220, 120, 255), 4);
  std::vector<ImVec4> placed;  // x0, y0, x1, y1
  auto place = [&](const Point& p, ImU32 col) {
    ImVec2 at(X(p.cost), Y(p.p99));
    ImVec2 sz = ImGui::CalcTextSize(p.label.c_str());
    const ImVec2 offsets[] = {{6, -16}, {6, 2}, {-sz.x - 6, -16}, {-sz.x - 6, 2}, {6, -30}, {6, 16}};
    for (ImVec2 d : offsets) {
      ImVec4 box(at.x + d.x, at.y + d.y, at.x + d.x + sz.x, at.y + d.y + sz.y);
      if (box.x < a.x || box.z > b.x || box.y < a.y || box.w > b.y) continue;
      bool clash = false;
      for (const auto& q : placed) clash |= !(box.z < q.x || box.x > q.z || box.w < q.y || box.y > q.w);
      if (clash) continue;
      placed.push_back(box);
      dl->AddText(ImVec2(box.x, box.y), col, p.label.c_str());
      return;
    }
  };
  place(fit_pt, IM_COL32(120, 240, 150, 255));
  for (const auto& p : pts)
    if (p.front) place(p, IM_COL32(230, 200, 190, 255));
  ImGui::Dummy(ImVec2(width, height));
}

}  // namespace relief::editor
