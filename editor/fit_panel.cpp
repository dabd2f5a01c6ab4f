#include "editor/fit_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "editor/ui.hpp"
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
  scene_mode_ = false;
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
  scene_fit_.reset();  // before the scene it measures
  fit_scene_.reset();
  error_.clear();
}

bool FitPanel::start_scene(double budget_px, bool all_cameras, int width, bool by_fetches) {
  cancel();
  scene_mode_ = true;
  budget_px_ = float(budget_px);
  all_cameras_ = all_cameras;
  scene_width_ = width;
  by_fetches_ = by_fetches;
  auto refuse = [&](const std::string& why) {
    error_ = why;
    log_.status("Fit: " + why, true);
    return false;
  };
  if (!scene_.scene) return refuse("no scene is loaded (File > Open scene...)");
  const Graph& g = doc_.graph();
  bench::MaterialStage ms;
  std::string err;
  if (!bench::find_material_stage(g, -1, &ms, &err)) return refuse(err);
  if (!ms.uv_problem.empty()) return refuse(ms.uv_problem);
  auto img = load_image(g.resolve(ms.texture), &err);
  if (!img) return refuse(err);
  // The scene as it is now: a reload while the fit runs does not change what it measures.
  fit_scene_ = std::make_unique<Scene>(*scene_.scene);
  std::vector<SceneCamera> cams;
  if (!all_cameras && preview_camera) cams.push_back(preview_camera());
  else cams = fit_scene_->cameras.empty() ? std::vector<SceneCamera>{fit_scene_->framing_camera()} : fit_scene_->cameras;
  std::vector<bench::SceneView> views;
  for (const auto& c : cams) {
    bench::SceneView v;
    if (!bench::scene_view(*fit_scene_, c, width, 0, ms, *img, &v, &err)) return refuse("camera \"" + c.name + "\": " + err);
    if (v.px.covered == 0) return refuse("camera \"" + c.name + "\" sees none of the scene");
    views.push_back(std::move(v));
  }
  bench::SceneFitOptions o;
  o.budget_px = budget_px;
  o.cost_by_time = !by_fetches;
  o.software = software_device();
  o.warmup = 3;
  o.frames = o.software ? 5 : 15;
  o.scene = fit_scene_.get();
  o.cameras = cams;
  stage_ = ms.stage;
  scene_fit_ = std::make_unique<bench::SceneFitter>(g, ms, *img, [](const fs::path& p, std::string* e) { return load_image(p, e); },
                                                    std::move(views), o);
  started_ = now_s();
  last_update_end_ = 0;
  open = true;
  char buf[160];
  std::snprintf(buf, sizeof buf, "fit: started for the scene on node %d (%zu camera(s), %d pixels wide, budget %g px, cost by %s)", stage_,
                cams.size(), width, budget_px, by_fetches ? "fetches" : "time");
  log_.print(buf);
  return true;
}

// The fit's steps share the time with the editor's frames: each frame gives them twice what the frame itself took
// (between 30 and 250 ms), so the fit runs at about two thirds of its own speed and the editor still answers. A step
// of the scene fit traces a candidate at one camera (costed by time, its last step also times its renders through
// every camera): it may take longer than the frame's share.
void FitPanel::run_steps(const std::function<bool(std::string*)>& step) {
  double t0 = now_s();
  double frame = last_update_end_ > 0 ? t0 - last_update_end_ : 0.03;
  double until = t0 + std::clamp(2 * frame, 0.03, 0.25);
  {
    KeepFramebuffer keep;
    while (running() && now_s() < until)
      if (!step(&error_)) {
        log_.status("Fit: " + error_.substr(0, error_.find('\n')), true);
        log_.print("fit: failed: " + error_);
        break;
      }
  }
  last_update_end_ = now_s();
}

void FitPanel::update_scene() {
  run_steps([this](std::string* e) { return scene_fit_->step(e); });
  if (finished()) {
    const auto& r = scene_fit_->result();
    char buf[200];
    char footprint[96] = "no footprint branch";
    if (!r.choice.minified_bands.empty())
      std::snprintf(footprint, sizeof footprint, "%zu footprint branch(es) from %g texels/px", r.choice.minified_bands.size(), r.choice.min_texels);
    std::snprintf(buf, sizeof buf, "fit: scene fit done in %.1f s: %s, %zu view-angle band(s), check %s", now_s() - started_,
                  footprint, r.choice.bands.size(), r.check_passed ? "passed" : "failed");
    log_.print(buf);
    log_.print(bench::scene_fit_report(r, scene_fit_->views(), scene_fit_->options()));
    log_.status(r.check_passed ? "Fit done: Apply puts the scene's choice in the material"
                               : "Fit done, but its check missed the budget at a camera (see the report)", !r.check_passed);
  }
}

void FitPanel::update() {
  if (!running()) return;
  if (scene_fit_) return update_scene();
  run_steps([this](std::string* e) { return fit_->step(e); });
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
  if (scene_fit_) return apply_graph(bench::scene_fitted(doc_.graph(), scene_fit_->stage(), scene_fit_->result()));
  return apply_graph(fit_->fitted());
}

bool FitPanel::apply_graph(const Graph& fitted) {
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

// Called with the panel's window current (before its End), and at the top of draw() for a closed panel.
void FitPanel::log_changes() {
  if (!open) {
    if (logged_open_) log_.print("fit panel: closed");
    logged_open_ = false;
    logged_x_ = logged_y_ = logged_mode_ = logged_fetches_ = -1;
    return;
  }
  if (!logged_open_) log_.print("fit panel: opened");
  logged_open_ = true;
  // The position once the mouse has let go of it (a drag logs where it ended, not every step).
  ImVec2 pos = ImGui::GetWindowPos();
  int x = static_cast<int>(std::lround(pos.x)), y = static_cast<int>(std::lround(pos.y));
  if ((x != logged_x_ || y != logged_y_) && !ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "fit panel: at (%d, %d)", x, y);
    log_.print(buf);
    logged_x_ = x, logged_y_ = y;
  }
  int mode = scene_mode_ ? 1 : 0, fetches = by_fetches_ ? 1 : 0;
  if (mode != logged_mode_) log_.print(mode ? "fit panel: for the scene's pixels" : "fit panel: for a range of view angles");
  if (fetches != logged_fetches_) log_.print(fetches ? "fit panel: cost by fetches" : "fit panel: cost by time");
  logged_mode_ = mode, logged_fetches_ = fetches;
}

void FitPanel::draw() {
  if (!open) return log_changes();
  ImGui::SetNextWindowSize(ImVec2(620, 600), ImGuiCond_Appearing);
  ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x - 640, 40), ImGuiCond_Appearing);
  if (!ImGui::Begin("Fit to my scene", &open)) {
    ImGui::End();
    return;
  }
  if (scene_.scene) {
    ImGui::TextUnformatted("Fit for:");
    ImGui::SameLine();
    if (ImGui::RadioButton("a range of view angles", !scene_mode_)) scene_mode_ = false;
    ImGui::SameLine();
    if (ImGui::RadioButton("the scene's pixels", scene_mode_)) scene_mode_ = true;
  } else {
    scene_mode_ = false;
  }
  if (scene_mode_) {
    draw_scene_mode();
    log_changes();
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
  if (fit_ && !scene_fit_) {
    char overlay[200];
    double left = wall_left();
    if (running() && fit_->estimate_ready())
      std::snprintf(overlay, sizeof overlay, "%.0f%%  %s  (about %.0f s left)", 100 * fit_->progress(), fit_->status().c_str(), left);
    else
      std::snprintf(overlay, sizeof overlay, "%.0f%%  %s", 100 * fit_->progress(), fit_->status().c_str());
    progress_bar(fit_->progress(), overlay);
  }
  if (!error_.empty()) ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", error_.c_str());
  if (finished() && fit_) {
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
  if (finished() && fit_ && ImGui::CollapsingHeader("Report")) {
    std::string rep = fit_->report();
    ImGui::InputTextMultiline("##report", rep.data(), rep.size() + 1, ImVec2(-1, 220), ImGuiInputTextFlags_ReadOnly);
  }
  log_changes();
  ImGui::End();
}

void FitPanel::draw_scene_mode() {
  ImGui::TextWrapped("The cheapest dispatch for the pixels the scene's cameras see: branches by texel footprint (minified "
                     "pixels) and by view angle, each pixel's hit error in screen pixels within the budget (p99) at every "
                     "camera, every covered pixel traced against the exact intersection.");
  ImGui::SetNextItemWidth(120);
  ImGui::InputFloat("budget (screen pixels, p99)", &budget_px_, 0.05f, 0.5f, "%.3f");
  budget_px_ = std::clamp(budget_px_, 1e-3f, 100.0f);
  size_t n = scene_.scene ? std::max<size_t>(1, scene_.scene->cameras.size()) : 0;
  std::string all = "the scene's cameras (" + std::to_string(n) + ")";
  if (ImGui::RadioButton(all.c_str(), all_cameras_)) all_cameras_ = true;
  ImGui::SameLine();
  if (ImGui::RadioButton("the preview's view", !all_cameras_)) all_cameras_ = false;
  ImGui::SetNextItemWidth(120);
  ImGui::SliderInt("pixels across", &scene_width_, 64, 960, "%d", ImGuiSliderFlags_AlwaysClamp);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("each camera is traced this many pixels wide (its height from its aspect)");
  ImGui::SameLine();
  ImGui::Checkbox("cost = fetches", &by_fetches_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("cheapest by height fetches per pixel instead of timed renders of the scene");
  bool busy = running();
  ImGui::BeginDisabled(busy);
  if (ImGui::Button("Measure")) start_scene(budget_px_, all_cameras_, scene_width_, by_fetches_);
  ImGui::EndDisabled();
  if (busy) {
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) cancel();
  }
  if (scene_fit_) {
    char overlay[200];
    std::snprintf(overlay, sizeof overlay, "%.0f%%  %s", 100 * scene_fit_->progress(), scene_fit_->status().c_str());
    progress_bar(scene_fit_->progress(), overlay);
  }
  if (!error_.empty()) ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", error_.c_str());
  if (!finished() || !scene_fit_) return;
  const auto& r = scene_fit_->result();
  const char* unit = scene_fit_->options().cost_by_time ? "x floor" : " fetches";
  auto band = [&](const bench::FitBand& b, const char* where) {
    ImGui::Text("%s %5.1f-%5.1f deg: %s  (p99 %.3f px, %.2f fetches)", where, b.lo, b.hi,
                r.candidates[b.candidate].setting.label().c_str(), b.worst_p99, b.fetches);
  };
  if (!r.choice.minified_bands.empty()) {
    ImGui::Text("pixels of %g texels or more (%ld px):", r.choice.min_texels, r.choice.minified_pixels);
    for (const auto& b : r.choice.minified_bands) band(b, "  ");
    ImGui::Text("the other pixels (%ld px):", r.choice.banded_pixels);
  }
  for (const auto& b : r.choice.bands) band(b, "  ");
  ImGui::Text("cost %.2f%s per pixel%s", r.choice.cost, unit, r.tried.empty() ? "" : " (the fastest of the timed choices)");
  if (r.single >= 0)
    ImGui::TextDisabled("one setting for every pixel: %s, %.2f%s", r.candidates[r.single].setting.label().c_str(), r.single_cost, unit);
  for (size_t v = 0; v < r.check.size() && v < scene_fit_->views().size(); ++v)
    ImGui::Text("check at \"%s\": p99 %.3f px, max %.3f px, %ld hidden, %ld no hit", scene_fit_->views()[v].camera.c_str(),
                r.check[v].metrics.p99_px, r.check[v].metrics.max_px, r.check[v].hidden, r.check[v].no_hit);
  if (r.check_passed) ImGui::TextColored(ImVec4(0.5f, 0.9f, 0.5f, 1), "the check passed at every camera");
  else ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "the check missed the budget");
  if (ImGui::Button("Apply")) apply();
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("replace the material's stage with the choice (one undo step);\nthe preview's overlay shows its branches");
  if (ImGui::CollapsingHeader("Report")) {
    std::string rep = bench::scene_fit_report(r, scene_fit_->views(), scene_fit_->options());
    ImGui::InputTextMultiline("##report", rep.data(), rep.size() + 1, ImVec2(-1, 260), ImGuiInputTextFlags_ReadOnly);
  }
}

void FitPanel::draw_plot(float width, float height) {
  if (!finished() || !fit_) return;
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
