// The GPU bakers (gl/gpu_bake.hpp) against the CPU bakers (bake/bake.hpp) on the same height fields: the max
// pyramid and the distance volume bit for bit, the cone ratios within the device's rounding of sqrt and
// division. Odd sizes, every wrap, the height node's mapping, flat and spiky maps.
#include <gtest/gtest.h>

#include <cmath>

#include "bake/bake.hpp"
#include "core/model/material_io.hpp"
#include "gl/gpu_bake.hpp"
#include "gl/renderer.hpp"
#include "bench/bench.hpp"
#include "gl_fixture.hpp"
#include "helpers.hpp"
#include "io/image_io.hpp"

using namespace relief;

namespace {
class GpuBake : public test::GLTest {};

Image field(int w, int h, int kind) {
  Image img(w, h, 2);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float v = kind == 0 ? float((x * 7919 + y * 104729) % 1000) / 1000.0f  // noise
                : kind == 1 ? ((x * 13 + y * 7) % 29 == 0 ? 1.0f : 0.1f)     // thin spikes on a floor
                            : 0.5f + 0.4f * std::sin(x * 0.3f) * std::cos(y * 0.2f);  // smooth
      img.at(x, y, 0) = 0.25f;  // channel 0 unused: the sampler reads channel 1
      img.at(x, y, 1) = v;
    }
  return img;
}

struct Case {
  int w, h, kind;
  const char* wrap;
};
// 530 x 7: more than one of the 512-texel tiles the per-texel searches are dispatched in.
const Case kCases[] = {{1, 1, 0, "repeat"},  {2, 3, 0, "clamp"},    {37, 23, 0, "repeat"}, {37, 23, 1, "clamp"},
                       {31, 40, 1, "mirror"}, {48, 33, 2, "repeat"}, {530, 7, 1, "repeat"}};

// RELIEF_BAKE for one scope.
struct BakeMode {
  explicit BakeMode(const char* mode) { ::setenv("RELIEF_BAKE", mode, 1); }
  ~BakeMode() { ::unsetenv("RELIEF_BAKE"); }
};

HeightSampler sampler(const Image& img, const char* wrap) {
  HeightSampler s;
  s.image = &img;
  s.wrap = wrap;
  s.channel = 1;
  s.invert = true;
  s.scale = 0.9f;
  s.bias = 0.05f;
  return s;
}

Image gpu(const std::string& kind, const HeightSampler& s, int slices = 0, bool packed = false, GLint* format = nullptr) {
  BakeInfo info;
  info.kind = kind;
  info.slices = slices;
  info.packed = packed;
  gl::GpuBakeResult r;
  std::string err;
  EXPECT_TRUE(gl::gpu_bake(info, s, &r, &err)) << err;
  if (format) glGetTextureLevelParameteriv(r.texture.id(), 0, GL_TEXTURE_INTERNAL_FORMAT, format);
  return gl::read_back(r);
}

// The material drawn small at a grazing view, as the comparisons below draw it.
bool render_small(gl::Renderer& r, Image* out, std::string* err) {
  gl::RenderOptions opt;
  opt.width = 160;
  opt.height = 120;
  opt.camera.view_angle_deg = 70;
  return r.render(opt, out, err);
}

size_t differing_pixels(const Image& a, const Image& b) {
  size_t differ = a.pixels.size() == b.pixels.size() ? 0 : std::max(a.pixels.size(), b.pixels.size());
  for (size_t p = 0; p < a.pixels.size() && p < b.pixels.size(); ++p) differ += a.pixels[p] != b.pixels[p];
  return differ;
}

}  // namespace

TEST_F(GpuBake, MaxPyramidIsTheCpuPyramidBitForBit) {
  ASSERT_TRUE(gl::gpu_bakes_available());
  for (const Case& c : kCases) {
    Image img = field(c.w, c.h, c.kind);
    HeightSampler s = sampler(img, c.wrap);
    Image cpu = bake_max_pyramid(s, 2), g = gpu("maxpyramid", s);
    ASSERT_EQ(g.width, cpu.width);
    ASSERT_EQ(g.height, cpu.height);
    ASSERT_EQ(g.channels, 2);  // the maxima and the minima
    ASSERT_EQ(cpu.channels, 2);
    EXPECT_EQ(differing_pixels(g, cpu), 0u) << c.w << "x" << c.h << " " << c.wrap;
  }
}

TEST_F(GpuBake, DistanceVolumeIsTheCpuVolumeBitForBit) {
  for (const Case& c : kCases)
    for (int slices : {1, 8, 21}) {
      Image img = field(c.w, c.h, c.kind);
      HeightSampler s = sampler(img, c.wrap);
      Image cpu = bake_distance_volume(s, slices, 2), g = gpu("distance3d", s, slices);
      ASSERT_EQ(g.width, cpu.width);
      ASSERT_EQ(g.height, cpu.height);
      size_t differ = 0, far = 0;
      for (size_t p = 0; p < cpu.pixels.size(); ++p) {
        differ += g.pixels[p] != cpu.pixels[p];
        far += cpu.pixels[p] >= 2.0f;
      }
      EXPECT_EQ(differ, 0u) << c.w << "x" << c.h << " " << c.wrap << " slices " << slices;
      // The 8-bit form the renderer samples: RGBA8, and unpacked the same volume, heights bit for bit.
      GLint format = 0;
      Image p = gpu("distance3d", s, slices, true, &format);
      EXPECT_EQ(format, GL_RGBA8);
      ASSERT_EQ(p.pixels.size(), cpu.pixels.size());
      EXPECT_EQ(differing_pixels(p, cpu), 0u) << c.w << "x" << c.h << " " << c.wrap << " slices " << slices << " (8-bit form)";
      // The CPU's packing is the same bytes.
      EXPECT_EQ(unpack_distance_volume(pack_distance_volume(cpu, slices), c.w, c.h, slices).pixels, cpu.pixels);
      if (c.kind == 1 && slices == 21) {
        EXPECT_GT(far, 0u);  // the spiky map has voxels far from the relief
      }
    }
}

TEST_F(GpuBake, ConeAndRelaxedConeMapsMatchTheCpuBakers) {
  double worst = 0;
  for (const Case& c : kCases) {
    Image img = field(c.w, c.h, c.kind);
    HeightSampler s = sampler(img, c.wrap);
    Image cpu = bake_cone_map(s, 2), g = gpu("conemap", s);
    ASSERT_EQ(g.width, cpu.width);
    ASSERT_EQ(g.height, cpu.height);
    ASSERT_EQ(g.channels, 2);
    Image rcpu = bake_relaxed_cone_map(s, 2), rg = gpu("relaxedcone", s);
    ASSERT_EQ(rg.channels, 3);
    size_t narrower = 0, wider = 0;
    for (int j = 0; j < c.h; ++j)
      for (int i = 0; i < c.w; ++i) {
        EXPECT_EQ(g.at(i, j, 0), cpu.at(i, j, 0));  // the texel heights
        for (int ch = 1; ch < 3; ++ch) {
          float a = ch == 1 ? cpu.at(i, j, 1) : rcpu.at(i, j, 2), b = ch == 1 ? g.at(i, j, 1) : rg.at(i, j, 2);
          double rel = std::abs(double(a) - b) / std::max(1e-6, double(std::abs(a)));
          worst = std::max(worst, rel);
          ASSERT_LE(rel, 1e-5) << c.w << "x" << c.h << " " << c.wrap << " texel " << i << "," << j << " channel " << ch
                               << ": CPU " << a << ", GPU " << b;
          narrower += b < a;
          wider += b > a;
        }
        EXPECT_EQ(rg.at(i, j, 1), g.at(i, j, 1));  // the relaxed map carries the conservative ratio
      }
    // The cones are not all capped: the comparison sees real ratios.
    float lo = 1e30f;
    for (int j = 0; j < c.h; ++j)
      for (int i = 0; i < c.w; ++i) lo = std::min(lo, cpu.at(i, j, 1));
    if (c.w > 2) {
      EXPECT_LT(lo, kMaxCone) << c.w << "x" << c.h;
    }
  }
  RecordProperty("worst_relative_difference", std::to_string(worst));
}

// The bakes read the height texture the renderer uploaded (level 0, in the image's own precision: 8- and 16-bit
// images as UNORM), not the CPU's image: bit for bit the CPU pyramid of the image the texture was made from.
TEST_F(GpuBake, BakesReadTheUploadedHeightTexture) {
  for (int bits : {8, 16, 32}) {
    Image img = field(37, 23, 0), other = field(37, 23, 1);
    const double q = bits == 8 ? 255.0 : 65535.0;
    for (Image* m : {&img, &other}) {
      m->bits = bits;
      if (bits < 32)
        for (float& v : m->pixels) v = float(std::round(v * q) / q);  // what the file held
    }
    HeightSampler s = sampler(img, "repeat"), so = sampler(other, "repeat");
    gl::Texture tex = gl::upload_texture(other, "repeat");  // not s.image: the bake must follow the texture
    BakeInfo info;
    info.kind = "maxpyramid";
    gl::GpuBakeResult r;
    std::string err;
    ASSERT_TRUE(gl::gpu_bake(info, s, tex.id(), &r, &err)) << err;
    Image g = gl::read_back(r), want = bake_max_pyramid(so, 2), image_pyramid = bake_max_pyramid(s, 2);
    ASSERT_EQ(g.pixels.size(), want.pixels.size());
    EXPECT_EQ(differing_pixels(g, want), 0u) << bits << "-bit";
    EXPECT_GT(differing_pixels(g, image_pyramid), 0u) << bits << "-bit: the bake read the image, not the texture";
    info.kind = "relaxedcone";  // its top comes from the pyramid's root on the device
    ASSERT_TRUE(gl::gpu_bake(info, s, tex.id(), &r, &err)) << err;
    Image rg = gl::read_back(r), rcpu = bake_relaxed_cone_map(so, 2);
    ASSERT_EQ(rg.pixels.size(), rcpu.pixels.size());
    for (size_t p = 0; p < rg.pixels.size(); ++p)
      ASSERT_LE(std::abs(double(rg.pixels[p]) - rcpu.pixels[p]), 1e-5 * std::max(1.0, std::abs(double(rcpu.pixels[p])))) << bits << "-bit, value " << p;
  }
}

TEST_F(GpuBake, AnUnknownKindIsRefused) {
  Image img = field(4, 4, 0);
  HeightSampler s = sampler(img, "repeat");
  BakeInfo info;
  info.kind = "octree";
  gl::GpuBakeResult r;
  std::string err;
  EXPECT_FALSE(gl::gpu_bake(info, s, &r, &err));
  EXPECT_NE(err.find("octree"), std::string::npos);
}

// The renderer's GPU path (RELIEF_BAKE=gpu): every shipped material with a bake renders the same picture as
// with the CPU bakers, and the build report names the bakes the GPU ran.
TEST_F(GpuBake, MaterialsRenderTheSameWithGpuBakes) {
  int materials = 0;
  for (const char* name : {"spikes_pyramidal.json", "noise_cone.json", "stones_sphere.json"}) {
    auto loaded = load_material(test::assets_dir() / "materials" / name);
    ASSERT_TRUE(loaded.graph) << name;
    Image pictures[2];
    for (int gpu = 0; gpu < 2; ++gpu) {
      BakeMode mode(gpu ? "gpu" : "cpu");
      gl::Renderer r([](const std::filesystem::path& p, std::string* e) { return load_image(p, e); });
      std::string err;
      gl::BuildReport rep;
      ASSERT_TRUE(r.set_material(*loaded.graph, name, &err, {}, &rep)) << err;
      EXPECT_EQ(rep.gpu_bakes.size(), gpu ? 1u : 0u) << name;
      // A distance volume of this size is read as floats, as the export reads it (the 8-bit form is for volumes
      // past RELIEF_PACK_DISTANCE_ABOVE_MB (512) or the device's 3D textures: RendererPacksOnlyLargeDistanceVolumes).
      if (std::string(name) == "stones_sphere.json") {
        ASSERT_TRUE(rep.generated);
        ASSERT_EQ(rep.generated->bakes.size(), 1u);
        EXPECT_FALSE(rep.generated->bakes[0].packed);
        EXPECT_NE(rep.generated->fragment.text.find("#define RELIEF_DISTANCE_PACKED 0"), std::string::npos);
      }
      EXPECT_EQ(r.prepare_cache().bakes_run, gpu ? 0 : 1) << name;
      ASSERT_TRUE(render_small(r, &pictures[gpu], &err)) << err;
    }
    EXPECT_EQ(differing_pixels(pictures[0], pictures[1]), 0u) << name;
    ++materials;
  }
  EXPECT_EQ(materials, 3);
}

// Float distance volumes for speed; the 8-bit form once the float volume passes RELIEF_PACK_DISTANCE_ABOVE_MB,
// on either bake path, rendering the same picture.
TEST_F(GpuBake, RendererPacksOnlyLargeDistanceVolumes) {
  auto loaded = load_material(test::assets_dir() / "materials" / "stones_sphere.json");
  ASSERT_TRUE(loaded.graph);
  Image pictures[2];
  for (int small_limit = 0; small_limit < 2; ++small_limit) {
    if (small_limit) setenv("RELIEF_PACK_DISTANCE_ABOVE_MB", "0.5", 1);  // this 256^2 x 17 volume is 4.25 MiB
    gl::Renderer r([](const std::filesystem::path& p, std::string* e) { return load_image(p, e); });
    std::string err;
    gl::BuildReport rep;
    ASSERT_TRUE(r.set_material(*loaded.graph, "stones_sphere.json", &err, {}, &rep)) << err;
    unsetenv("RELIEF_PACK_DISTANCE_ABOVE_MB");
    ASSERT_TRUE(rep.generated);
    ASSERT_EQ(rep.generated->bakes.size(), 1u);
    EXPECT_EQ(rep.generated->bakes[0].packed, small_limit == 1);
    EXPECT_NE(rep.generated->fragment.text.find(small_limit ? "#define RELIEF_DISTANCE_PACKED 1" : "#define RELIEF_DISTANCE_PACKED 0"),
              std::string::npos);
    ASSERT_TRUE(render_small(r, &pictures[small_limit], &err)) << err;
  }
  EXPECT_EQ(differing_pixels(pictures[0], pictures[1]), 0u) << "the 8-bit volume traced another picture than the float one";
}

// A distance volume wider than the device's 3D textures is refused with the reason and the node, on both bake
// paths, and the renderer keeps its previous material.
TEST_F(GpuBake, AVolumeLargerThanTheDeviceIsRefusedByName) {
  GLint max3d = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
  ASSERT_GT(max3d, 0);
  relief::bench::HeightMap map{"wide", field(max3d + 1, 2, 2)};
  relief::bench::Setting sphere{"sphere", {{"slices", Value::i(4)}}};
  Graph g = relief::bench::bench_graph(sphere, map, 0.05);
  for (const char* mode : {"cpu", "gpu"}) {
    BakeMode m(mode);
    gl::Renderer r([&](const std::filesystem::path&, std::string*) -> std::optional<Image> { return map.image; });
    CodegenOptions no_files;
    no_files.check_textures = false;
    std::string err;
    EXPECT_FALSE(r.set_material(g, "wide.json", &err, no_files)) << mode;
    EXPECT_NE(err.find("wide.json: node 3: the distance volume"), std::string::npos) << err;
    EXPECT_NE(err.find("larger than this device's 3D textures"), std::string::npos) << err;
  }
}
