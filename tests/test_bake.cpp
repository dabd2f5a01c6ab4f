// Bakes: the max pyramid's invariants, the cache (a second load bakes nothing), and bakes only for
// materials whose reachable stages need them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "bake/bake.hpp"
#include "core/codegen/codegen.hpp"
#include "core/model/material_io.hpp"
#include "helpers.hpp"

using namespace relief;
namespace fs = std::filesystem;

namespace {
struct CacheDir {
  fs::path dir = fs::temp_directory_path() / ("relief-bake-test-" + std::to_string(::getpid()));
  CacheDir() {
    fs::remove_all(dir);
    ::setenv("RELIEF_CACHE_DIR", dir.c_str(), 1);
  }
  ~CacheDir() { fs::remove_all(dir); }
};
Image noise(int w, int h) {
  Image img(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y, 0) = float((x * 7919 + y * 104729) % 1000) / 1000.0f;
  return img;
}
}  // namespace

TEST(Bake, MaxPyramidBoundsEveryBilinearCell) {
  for (auto [w, h] : {std::pair{1, 1}, {2, 2}, {317, 193}, {64, 5}}) {
    for (const char* wrap : {"repeat", "clamp"}) {
      Image img = noise(w, h);
      HeightSampler s;
      s.image = &img;
      s.wrap = wrap;
      Image p = bake_max_pyramid(s, 2);
      ASSERT_EQ(int(p.at(0, 0, 0)), w);
      ASSERT_EQ(int(p.at(1, 0, 0)), h);
      int levels = int(p.at(2, 0, 0));
      std::vector<int> lw{w}, lh{h}, row{1 + h};
      for (int l = 1; l < levels; ++l) {
        row.push_back(row.back() + lh.back());
        lw.push_back((lw.back() + 1) / 2);
        lh.push_back((lh.back() + 1) / 2);
      }
      EXPECT_EQ(lw.back(), 1);
      EXPECT_EQ(lh.back(), 1);
      ASSERT_EQ(p.channels, 2);
      // Level 0: the max (R) and min (G) of each cell's four (wrapped) corners; texel rows hold the heights themselves.
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
          EXPECT_EQ(p.at(i, 1 + j, 0), img.at(i, j, 0));
          EXPECT_EQ(p.at(i, 1 + j, 1), img.at(i, j, 0));
          float m = std::max({s.texel(i, j), s.texel(i + 1, j), s.texel(i, j + 1), s.texel(i + 1, j + 1)});
          float lo = std::min({s.texel(i, j), s.texel(i + 1, j), s.texel(i, j + 1), s.texel(i + 1, j + 1)});
          ASSERT_EQ(p.at(i, row[0] + j, 0), m) << w << "x" << h << " " << wrap;
          ASSERT_EQ(p.at(i, row[0] + j, 1), lo) << w << "x" << h << " " << wrap;
        }
      // Every node is the max of its children's maxima and the min of their minima; the top holds the global extremes.
      for (int l = 1; l < levels; ++l)
        for (int j = 0; j < lh[l]; ++j)
          for (int i = 0; i < lw[l]; ++i) {
            float m = 0, lo = 1;
            for (int dj = 0; dj < 2; ++dj)
              for (int di = 0; di < 2; ++di)
                if (2 * i + di < lw[l - 1] && 2 * j + dj < lh[l - 1]) {
                  m = std::max(m, p.at(2 * i + di, row[l - 1] + 2 * j + dj, 0));
                  lo = std::min(lo, p.at(2 * i + di, row[l - 1] + 2 * j + dj, 1));
                }
            ASSERT_EQ(p.at(i, row[l] + j, 0), m);
            ASSERT_EQ(p.at(i, row[l] + j, 1), lo);
          }
    }
  }
}

TEST(Bake, DistanceVolumeIsTheChebyshevDistanceToTheRelief) {
  for (const char* wrap : {"repeat", "clamp"}) {
    Image img = noise(12, 9);
    HeightSampler s;
    s.image = &img;
    s.wrap = wrap;
    const int S = 6;
    Image v = bake_distance_volume(s, S, 2);
    ASSERT_EQ(v.width, 12);
    ASSERT_EQ(v.height, 9 * (S + 1));
    auto solid = [&](int i, int j, int k) {
      float m = std::max({s.texel(i, j), s.texel(i + 1, j), s.texel(i, j + 1), s.texel(i + 1, j + 1)});
      return m >= float(k) / S;
    };
    auto wrapi = [&](int i, int n) { return std::string(wrap) == "clamp" ? std::clamp(i, 0, n - 1) : ((i % n) + n) % n; };
    for (int k = 0; k < S; ++k)
      for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 12; ++i) {
          int best = kMaxDistance;
          for (int dk = -S; dk <= S; ++dk)
            for (int dj = -12; dj <= 12; ++dj)
              for (int di = -12; di <= 12; ++di) {
                int kk = k + dk;
                if (kk < 0 || kk >= S) continue;
                if (solid(wrapi(i + di, 12), wrapi(j + dj, 9), kk))
                  best = std::min(best, std::max({std::abs(di), std::abs(dj), std::abs(dk)}));
              }
          ASSERT_EQ(int(v.pixels[(size_t(k) * 9 + j) * 12 + i]), best) << wrap << " voxel " << i << "," << j << "," << k;
        }
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 12; ++i) EXPECT_EQ(v.pixels[(size_t(S) * 9 + j) * 12 + i], img.at(i, j, 0));
  }
}

TEST(Bake, ConesHoldNoPointOfTheBilinearSurface) {
  // Every cone, checked against a dense sampling of the bilinear surface around its apex.
  for (const char* wrap : {"repeat", "clamp", "mirror"}) {
    Image img = noise(24, 17);
    HeightSampler s;
    s.image = &img;
    s.wrap = wrap;
    Image cones = bake_cone_map(s, 2);
    for (int j = 0; j < 17; ++j)
      for (int i = 0; i < 24; ++i) {
        float ht = cones.at(i, j, 0), r = cones.at(i, j, 1);
        ASSERT_GT(r, 0.0f);
        for (float dy = -30; dy <= 30; dy += 0.5f)
          for (float dx = -30; dx <= 30; dx += 0.5f) {
            float px = i + dx, py = j + dy, fx = std::floor(px), fy = std::floor(py);
            int ci = int(fx), cj = int(fy);
            float tx = px - fx, ty = py - fy;
            float h = (s.texel(ci, cj) * (1 - tx) + s.texel(ci + 1, cj) * tx) * (1 - ty) +
                      (s.texel(ci, cj + 1) * (1 - tx) + s.texel(ci + 1, cj + 1) * tx) * ty;
            ASSERT_LE((h - ht) * r, std::sqrt(dx * dx + dy * dy) + 1e-3f) << wrap << " texel " << i << "," << j;
          }
      }
  }
}

TEST(Bake, RelaxedConesAreTheConeMapPlusWiderRatios) {
  Image img = noise(48, 40);
  HeightSampler s;
  s.image = &img;
  Image cones = bake_cone_map(s, 2), relaxed = bake_relaxed_cone_map(s, 2);
  ASSERT_EQ(relaxed.channels, 3);
  int wider = 0;
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 48; ++i) {
      EXPECT_EQ(relaxed.at(i, j, 0), cones.at(i, j, 0));
      EXPECT_EQ(relaxed.at(i, j, 1), cones.at(i, j, 1));
      EXPECT_GE(relaxed.at(i, j, 2), cones.at(i, j, 1)) << "never narrower than the conservative cone";
      EXPECT_LE(relaxed.at(i, j, 2), kMaxCone);
      wider += relaxed.at(i, j, 2) > 1.5f * cones.at(i, j, 1);
    }
  // On rolling noise most apex rays enter the surface once: the relaxed cones are much wider.
  EXPECT_GT(wider, 48 * 40 / 2);
}

TEST(Bake, SecondLoadComesFromTheCacheAndChangesInvalidateIt) {
  CacheDir cache;
  Image img = noise(128, 128);
  HeightSampler s;
  s.image = &img;
  BakeInfo info;
  info.kind = "maxpyramid";
  BakeResult first, second, scaled;
  std::string err;
  ASSERT_TRUE(bake(info, s, &first, &err)) << err;
  EXPECT_FALSE(first.from_cache);
  ASSERT_TRUE(fs::exists(first.cache_path));
  ASSERT_TRUE(bake(info, s, &second, &err)) << err;
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(second.image.pixels, first.image.pixels);
  s.scale = 0.5f;  // a different mapping is a different bake
  ASSERT_TRUE(bake(info, s, &scaled, &err)) << err;
  EXPECT_FALSE(scaled.from_cache);
  EXPECT_NE(scaled.cache_path, first.cache_path);
  img.at(3, 3, 0) = 0.999f;  // so is different content
  s.scale = 1.0f;
  BakeResult edited;
  ASSERT_TRUE(bake(info, s, &edited, &err));
  EXPECT_FALSE(edited.from_cache);
  // A damaged cache file is rebuilt, not trusted.
  std::ofstream(first.cache_path, std::ios::trunc) << "garbage";
  img.at(3, 3, 0) = noise(128, 128).at(3, 3, 0);
  BakeResult rebuilt;
  ASSERT_TRUE(bake(info, s, &rebuilt, &err));
  EXPECT_FALSE(rebuilt.from_cache);
  EXPECT_EQ(rebuilt.image.pixels, first.image.pixels);
}

TEST(Bake, OnlyMaterialsThatNeedABakeAskForOne) {
  // Every shipped material: a bake exactly when a reachable stage traces a baked structure.
  for (const auto& e : fs::directory_iterator(test::assets_dir() / "materials")) {
    LoadResult r = load_material(e.path());
    ASSERT_TRUE(r.graph);
    CodegenResult g = generate(*r.graph, Target::GLSL450, e.path().string());
    ASSERT_TRUE(g.shader) << e.path();
    size_t baked = 0;
    for (int id : g.shader->nodes) {
      baked += test::is_baked(r.graph->find(id)->type);
    }
    EXPECT_EQ(g.shader->bakes.size(), baked) << e.path();
  }
  // An unconnected pyramidal node bakes nothing.
  test::Builder b;
  b.g = test::make_material("pom", test::Normals::NormalMap);
  int tex = b.node("texture", {{"file", Value::tex("../textures/steps_height.png")}});
  int h = b.node("height"), p = b.node("pyramidal");
  b.link(tex, "tex", h, "map").link(h, "field", p, "field");
  CodegenResult g = generate(b.g, Target::GLSL450, "m");
  ASSERT_TRUE(g.shader);
  EXPECT_TRUE(g.shader->bakes.empty());
}

// The bake-kind table is what every baker and the code generator go by: each kind's CPU baker makes the channels
// and layers the table states (the depth rule), codegen declares a sampler3D exactly for the volume kinds, and the
// names a stage file may write are the table's.
TEST(BakeKinds, TheTableDescribesWhatTheBakersMake) {
  CacheDir cache;
  Image img = noise(12, 10);
  HeightSampler h;
  h.image = &img;
  ASSERT_EQ(bake_kinds().size(), 4u);
  for (const BakeKind& k : bake_kinds()) {
    EXPECT_EQ(find_bake_kind(k.name), &k);
    EXPECT_NE(bake_kind_names().find(k.name), std::string::npos);
    EXPECT_GT(std::string(k.layout).size(), 20u) << k.name;
    for (int slices : {1, 7, 300}) {
      BakeInfo info;
      info.kind = k.name;
      info.slices = slices;
      BakeResult r;
      std::string err;
      ASSERT_TRUE(bake(info, h, &r, &err, false)) << k.name << ": " << err;
      EXPECT_EQ(r.depth, k.layers(slices)) << k.name;
      EXPECT_EQ(r.depth, k.volume ? std::min(slices, 256) + 1 : 1) << k.name;
      EXPECT_EQ(r.image.channels, k.channels) << k.name;
      if (!k.needs_pyramid) {
        EXPECT_EQ(r.image.height, img.height * r.depth) << k.name;  // layers stacked along the rows
      }
      if (!k.volume) break;
    }
  }
  EXPECT_EQ(find_bake_kind("maxPyramid"), nullptr);
  BakeInfo bad;
  bad.kind = "octree";
  BakeResult r;
  std::string err;
  EXPECT_FALSE(bake(bad, h, &r, &err, false));
  EXPECT_NE(err.find("maxpyramid, distance3d, conemap, relaxedcone"), std::string::npos) << err;
}
