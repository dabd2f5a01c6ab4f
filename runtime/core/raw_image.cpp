#include "core/raw_image.hpp"

#include <cstring>
#include <sstream>

#include "core/atomic_file.hpp"

namespace relief {

bool save_raw(const std::filesystem::path& path, const Image& img, std::string* error) {
  std::string out = "RELIEFRAW 1\n" + std::to_string(img.width) + " " + std::to_string(img.height) + " " +
                    std::to_string(img.channels) + "\n";
  out.append(reinterpret_cast<const char*>(img.pixels.data()), img.pixels.size() * sizeof(float));
  return write_file_atomic(path, out, error);
}

std::optional<Image> load_raw(const std::filesystem::path& path, std::string* error) {
  std::string text;
  if (!read_file(path, &text, error)) return std::nullopt;
  std::istringstream in(text);
  std::string magic, version;
  int w = 0, h = 0, c = 0;
  in >> magic >> version >> w >> h >> c;
  in.get();
  size_t header = size_t(in.tellg());
  if (!in || magic != "RELIEFRAW" || version != "1" || w < 1 || h < 1 || c < 1 || c > 4 || w > 16384 || h > 16384 ||
      text.size() - header != size_t(w) * h * c * sizeof(float)) {
    if (error) *error = path.string() + ": not a Relief raw image (or truncated)";
    return std::nullopt;
  }
  Image img(w, h, c);
  std::memcpy(img.pixels.data(), text.data() + header, img.pixels.size() * sizeof(float));
  return img;
}

}  // namespace relief
