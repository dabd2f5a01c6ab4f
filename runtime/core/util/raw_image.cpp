#include "core/util/raw_image.hpp"

#include <cstring>
#include <cstdio>

#include "core/util/atomic_file.hpp"

namespace relief {

bool save_raw(const std::filesystem::path& path, const Image& img, std::string* error) {
  std::string out = "RELIEFRAW 1\n" + std::to_string(img.width) + " " + std::to_string(img.height) + " " +
                    std::to_string(img.channels) + " " + std::to_string(img.bits) + "\n";
  out.append(reinterpret_cast<const char*>(img.pixels.data()), img.pixels.size() * sizeof(float));
  return write_file_atomic(path, out, error);
}

std::optional<Image> load_raw(const std::filesystem::path& path, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<Image> {
    if (error) *error = path.string() + ": " + why;
    return std::nullopt;
  };
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return fail("cannot open");
  char header[64] = {0};
  int w = 0, h = 0, c = 0, bits = 32;
  // The second line: width, height, channels, and the precision it is sampled in (Image::bits; 32 when absent).
  bool ok = std::fgets(header, sizeof header, f) && std::strcmp(header, "RELIEFRAW 1\n") == 0 &&
            std::fgets(header, sizeof header, f) && std::sscanf(header, "%d %d %d %d", &w, &h, &c, &bits) >= 3;
  if (!ok || w < 1 || h < 1 || c < 1 || c > 4 || w > 16384 || h > 16384 || (bits != 8 && bits != 16 && bits != 32)) {
    std::fclose(f);
    return fail("not a Relief raw image");
  }
  Image img(w, h, c);
  img.bits = bits;
  size_t n = std::fread(img.pixels.data(), sizeof(float), img.pixels.size(), f);
  bool trailing = std::fgetc(f) != EOF;
  std::fclose(f);
  if (n != img.pixels.size() || trailing) return fail("truncated or oversized raw image");
  return img;
}

}  // namespace relief
