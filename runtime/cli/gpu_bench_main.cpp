// relief-gpu-bench: `relief bench` for the GPU machine. It links the core, GL and the benchmark only (no
// image library), and reads the height maps as raw floats that `relief bench --write-raw DIR` prepared.
// Usage: relief-gpu-bench --maps RAWDIR --out DIR [--quick]
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <string>

#include "bench/bench.hpp"
#include "core/raw_image.hpp"
#include "gl/context.hpp"

int main(int argc, char** argv) {
  std::string maps_dir, out_dir;
  bool quick = false;
  std::string command = "relief-gpu-bench";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    command += " " + a;
    if (a == "--maps" && i + 1 < argc) maps_dir = argv[++i], command += std::string(" ") + argv[i];
    else if (a == "--out" && i + 1 < argc) out_dir = argv[++i], command += std::string(" ") + argv[i];
    else if (a == "--quick") quick = true;
    else {
      std::fprintf(stderr, "Usage: relief-gpu-bench --maps RAWDIR --out DIR [--quick]\n");
      return 2;
    }
  }
  if (maps_dir.empty() || out_dir.empty()) {
    std::fprintf(stderr, "Usage: relief-gpu-bench --maps RAWDIR --out DIR [--quick]\n");
    return 2;
  }
  std::vector<relief::bench::HeightMap> maps;
  for (const auto& e : std::filesystem::directory_iterator(maps_dir)) {
    if (e.path().extension() != ".raw") continue;
    std::string err;
    auto img = relief::load_raw(e.path(), &err);
    if (!img) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 3;
    }
    maps.push_back({e.path().stem().string(), *img});
  }
  std::sort(maps.begin(), maps.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::string err;
  auto ctx = relief::gl::HeadlessContext::create(&err);
  if (!ctx) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 4;
  }
  relief::bench::Options opt = quick ? relief::bench::quick_options() : relief::bench::Options{};
  opt.software = ctx->is_software();
  std::vector<relief::bench::Case> cases;
  auto t0 = std::chrono::steady_clock::now();
  if (!relief::bench::run(opt, maps, relief::bench::default_settings(quick), &cases, &err,
                          [](const std::string& l) { std::printf("%s\n", l.c_str()); std::fflush(stdout); })) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 5;
  }
  std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  relief::bench::Provenance p{command, ctx->renderer() + " / " + ctx->version(), date};
  if (!relief::bench::write_results(out_dir, cases, p, &err)) {
    std::fprintf(stderr, "relief-gpu-bench: %s\n", err.c_str());
    return 3;
  }
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%zu cases in %.0f s on %s; results in %s\n", cases.size(), s, p.device.c_str(), out_dir.c_str());
  return 0;
}
