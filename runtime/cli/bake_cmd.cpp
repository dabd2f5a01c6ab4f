// relief bake: every bake a material needs, with its time, memory and cache path.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "bake/bake.hpp"
#include "cli/cli.hpp"
#include "core/model/material_io.hpp"
#include "io/image_io.hpp"

namespace relief::cli {

namespace {
const char* kBakeHelp = R"(Usage: relief bake MATERIAL [--no-cache]
       relief bake --timing N[,N...]

Runs every bake that the stages reachable from the material's output need (each stage file's @bake: a max
pyramid, a distance volume, a cone map), through the cache ($RELIEF_CACHE_DIR, else ~/.cache/relief), and
prints what it made, how long it took, its memory and the cache file. A material with no such stage bakes nothing.
--no-cache bakes again without reading or writing the cache. --timing bakes every kind (distance volume with 32
slices) for a synthetic N x N height map of each size (no cache) and prints the times, for docs/BAKING.md.
)";

void print_result(const BakeInfo& b, const BakeResult& r) {
  std::printf("node %d: %s %dx%d floats, %.2f MiB, %s in %.1f ms%s%s\n", b.stage, b.kind.c_str(),
              r.image.width, r.image.height, r.bytes() / 1048576.0, r.from_cache ? "read from the cache" : "baked",
              r.milliseconds, r.cache_path.empty() ? "" : " -> ", r.cache_path.c_str());
}
}  // namespace

int cmd_bake(const Args& a, const std::vector<std::string>&) {
  std::string err;
  if (auto sizes = a.get("--timing")) {
    std::istringstream in(*sizes);
    for (std::string tok; std::getline(in, tok, ',');) {
      int n = std::atoi(tok.c_str());
      if (n < 1 || n > 8192) {
        std::fprintf(stderr, "relief bake: --timing %s: sizes 1..8192\n", tok.c_str());
        return kUsage;
      }
      Image img(n, n, 1);
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) img.at(x, y, 0) = 0.5f + 0.5f * std::sin(x * 0.07f) * std::cos(y * 0.05f);
      HeightSampler h;
      h.image = &img;
      for (const BakeKind& kind : bake_kinds()) {
        BakeInfo info;
        info.kind = kind.name;
        info.slices = 32;
        BakeResult r;
        if (!bake(info, h, &r, &err, false)) {
          std::fprintf(stderr, "relief bake: %s\n", err.c_str());
          return kIoError;
        }
        std::printf("%dx%d: %-10s %dx%d%s floats, %7.2f MiB, %8.1f ms\n", n, n, kind.name, r.image.width,
                    r.image.height / r.depth, r.depth > 1 ? ("x" + std::to_string(r.depth)).c_str() : "",
                    r.bytes() / 1048576.0, r.milliseconds);
      }
    }
    return kOk;
  }
  bool use_cache = !a.has("--no-cache");
  if (a.positional.size() != 1) {
    std::fprintf(stderr, "Usage: relief bake MATERIAL [--no-cache]\n");
    return kUsage;
  }
  Graph graph;
  std::string label;
  if (int rc = load_graph(a.positional[0], &graph, &label)) return rc;  // the exit codes every command gives
  CodegenResult gen = generate(graph, Target::GLSL450, a.positional[0]);
  if (!gen.shader) {
    for (const auto& d : gen.diagnostics) std::fprintf(stderr, "%s\n", format(d).c_str());
    return kInvalidMaterial;
  }
  if (gen.shader->bakes.empty()) {
    std::printf("%s: nothing to bake (no stage that generates code needs a precomputed structure)\n",
                a.positional[0].c_str());
    return kOk;
  }
  for (const auto& b : gen.shader->bakes) {
    const SamplerInfo& smp = *std::find_if(gen.shader->samplers.begin(), gen.shader->samplers.end(),
                                           [&](const SamplerInfo& s) { return s.name == b.sampler; });
    auto img = load_image(smp.resolved, &err);
    if (!img) {
      std::fprintf(stderr, "%s: node %d (texture): %s\n", a.positional[0].c_str(), b.texture_node, err.c_str());
      return kIoError;
    }
    HeightSampler h = HeightSampler::from_graph(graph, b.height_node, &*img);
    BakeResult r;
    if (!bake(b, h, &r, &err, use_cache)) {
      std::fprintf(stderr, "%s: node %d: %s\n", a.positional[0].c_str(), b.stage, err.c_str());
      return kIoError;
    }
    print_result(b, r);
  }
  return kOk;
}

Command bake_command() {
  return {"bake",
          "  bake MATERIAL                  run every bake the material's stages need; print time, memory, cache path\n",
          kBakeHelp, {"--timing"}, {"--no-cache"}, cmd_bake};
}

}  // namespace relief::cli
