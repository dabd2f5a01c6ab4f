// Image loading: 8/16-bit PNG, TIFF, EXR half and float, 1-4 channels; bad files give clear errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "io/image_io.hpp"
#include "helpers.hpp"

using namespace relief;
namespace fs = std::filesystem;

namespace {
fs::path tmp(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("relief-img-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}
Image gradient(int w, int h, int c) {
  Image img(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) img.at(x, y, k) = float((x + 2 * y + 3 * k) % 17) / 16.0f;
  return img;
}
void expect_near(const Image& a, const Image& b, float tol) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.channels, b.channels);
  float worst = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) worst = std::max(worst, std::fabs(a.pixels[i] - b.pixels[i]));
  EXPECT_LE(worst, tol);
}
std::string load_error(const fs::path& p) {
  std::string err;
  auto img = load_image(p, &err);
  EXPECT_FALSE(img) << p;
  EXPECT_NE(err.find(p.string()), std::string::npos) << "error does not name the file: " << err;
  return err;
}
}  // namespace

TEST(Image, RoundTripsEveryFormatAndChannelCount) {
  for (int c = 1; c <= 4; ++c) {
    Image src = gradient(37, 23, c);  // odd sizes
    std::string err;
    struct F { std::string name; bool ok; float tol; };
    fs::path png8 = tmp("g8_" + std::to_string(c) + ".png"), png16 = tmp("g16_" + std::to_string(c) + ".png"),
             tif = tmp("g_" + std::to_string(c) + ".tif"), exrf = tmp("gf_" + std::to_string(c) + ".exr"),
             exrh = tmp("gh_" + std::to_string(c) + ".exr");
    ASSERT_TRUE(save_png(png8, src, &err, 8)) << err;
    ASSERT_TRUE(save_png(png16, src, &err, 16)) << err;
    ASSERT_TRUE(save_tiff(tif, src, &err, 16)) << err;
    ASSERT_TRUE(save_exr(exrf, src, {}, &err, false)) << err;
    ASSERT_TRUE(save_exr(exrh, src, {}, &err, true)) << err;
    std::pair<fs::path, float> files[] = {{png8, 0.5f / 255 + 1e-6f}, {png16, 1e-4f}, {tif, 1e-4f}, {exrf, 0.0f}, {exrh, 1e-3f}};
    for (const auto& [p, tol] : files) {
      auto img = load_image(p, &err);
      ASSERT_TRUE(img) << err;
      expect_near(*img, src, tol);
    }
  }
}

TEST(Image, RowsAreInGLOrder) {
  // The first row of a file is the top of the picture: v = 1, the last row of the Image.
  Image src(2, 2, 1);
  src.at(0, 1, 0) = 1.0f;  // top-left in GL order
  std::string err;
  fs::path p = tmp("order.exr");
  ASSERT_TRUE(save_exr(p, src, {}, &err));
  auto img = load_image(p, &err);
  ASSERT_TRUE(img);
  EXPECT_EQ(img->at(0, 1, 0), 1.0f);
  EXPECT_EQ(img->at(0, 0, 0), 0.0f);
}

TEST(Image, ShippedTexturesLoad) {
  for (const auto& e : fs::directory_iterator(test::assets_dir() / "textures")) {
    std::string err;
    auto img = load_image(e.path(), &err);
    ASSERT_TRUE(img) << err;
    EXPECT_FALSE(img->empty());
  }
}

TEST(Image, BadFilesGiveClearErrors) {
  EXPECT_NE(load_error(tmp("missing.png")).find("not found"), std::string::npos);
  fs::path empty = tmp("empty.png");
  std::ofstream(empty).close();
  EXPECT_NE(load_error(empty).find("empty"), std::string::npos);
  fs::path junk = tmp("junk.png");
  std::ofstream(junk) << "this is not a PNG file at all, just some text that goes on for a while";
  load_error(junk);
  fs::path unsupported = tmp("notes.xyz");
  std::ofstream(unsupported) << "hello";
  load_error(unsupported);
  // A truncated PNG: the header is fine, the data is cut.
  std::string err;
  fs::path good = tmp("full.png"), cut = tmp("cut.png");
  ASSERT_TRUE(save_png(good, gradient(64, 64, 3), &err));
  {
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  }
  load_error(cut);
  load_error(fs::temp_directory_path());  // a directory
  // Five channels are not a height, normal or colour map.
  fs::path five = tmp("five.exr");
  ASSERT_TRUE(save_exr(five, gradient(4, 4, 5), {}, &err)) << err;
  EXPECT_NE(load_error(five).find("channel"), std::string::npos);
}

TEST(Image, SizeLimitIsEnforced) {
  std::string err;
  fs::path p = tmp("big.png");
  ASSERT_TRUE(save_png(p, gradient(300, 200, 1), &err));
  ImageLimits limits;
  limits.max_pixels = 1000;
  auto img = load_image(p, &err, limits);
  EXPECT_FALSE(img);
  EXPECT_NE(err.find("limit"), std::string::npos) << err;
}
