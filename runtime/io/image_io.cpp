#include "io/image_io.hpp"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <system_error>

namespace relief {

namespace {

std::string oiio_error(std::string msg) {
  // Keep the first line: OIIO repeats context on later lines.
  auto nl = msg.find('\n');
  if (nl != std::string::npos) msg.resize(nl);
  return msg.empty() ? "unknown error" : msg;
}

std::filesystem::path temp_beside(const std::filesystem::path& path) {
  auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  return dir / ("." + path.stem().string() + ".tmp-" + std::to_string(::getpid()) + path.extension().string());
}

bool write_image(const std::filesystem::path& path, const Image& img, OIIO::TypeDesc format,
                 const std::vector<std::string>& names, std::string* error, bool clamp01) {
  if (img.empty()) {
    if (error) *error = path.string() + ": nothing to write (empty image)";
    return false;
  }
  auto tmp = temp_beside(path);
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out) {
    if (error) *error = path.string() + ": cannot write this format: " + oiio_error(OIIO::geterror());
    return false;
  }
  OIIO::ImageSpec spec(img.width, img.height, img.channels, format);
  if (!names.empty()) spec.channelnames = names;
  spec.attribute("oiio:UnassociatedAlpha", 1);  // write channels as given, never divided by alpha
  // Files store rows top-down; our rows are bottom-up.
  std::vector<float> rows(img.pixels.size());
  size_t stride = size_t(img.width) * img.channels;
  for (int y = 0; y < img.height; ++y)
    std::copy_n(img.pixels.begin() + size_t(img.height - 1 - y) * stride, stride, rows.begin() + size_t(y) * stride);
  if (clamp01)
    for (float& v : rows) v = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
  bool ok = out->open(tmp.string(), spec) && out->write_image(OIIO::TypeDesc::FLOAT, rows.data()) && out->close();
  if (!ok) {
    if (error) *error = path.string() + ": write failed: " + oiio_error(out->geterror());
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    if (error) *error = path.string() + ": cannot move the written file into place: " + ec.message();
    std::filesystem::remove(tmp, ec);
    return false;
  }
  return true;
}

}  // namespace

std::optional<Image> load_image(const std::filesystem::path& path, std::string* error, const ImageLimits& limits) {
  auto fail = [&](const std::string& msg) -> std::optional<Image> {
    if (error) *error = path.string() + ": " + msg;
    return std::nullopt;
  };
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return fail("file not found");
  if (!std::filesystem::is_regular_file(path, ec)) return fail("not a regular file");
  if (std::filesystem::file_size(path, ec) == 0) return fail("empty file");
  // Channels are data (heights, normals, masks), not colour with alpha: read them unpremultiplied.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path.string(), &config);
  if (!in) return fail("not a readable image (corrupt or unsupported format): " + oiio_error(OIIO::geterror()));
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1)
    return fail("unsupported image size " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                (spec.depth != 1 ? "x" + std::to_string(spec.depth) : ""));
  if (spec.nchannels < 1 || spec.nchannels > 4)
    return fail("unsupported channel count " + std::to_string(spec.nchannels) + " (Relief reads 1 to 4 channels)");
  if (spec.width > limits.max_side || spec.height > limits.max_side ||
      (long long)spec.width * spec.height > limits.max_pixels)
    return fail("image is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                ", over the limit of " + std::to_string(limits.max_side) + " per side and " +
                std::to_string(limits.max_pixels) + " pixels");
  Image img(spec.width, spec.height, spec.nchannels);
  std::vector<float> rows(img.pixels.size());
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, rows.data()))
    return fail("cannot decode the image (truncated or corrupt): " + oiio_error(in->geterror()));
  in->close();
  size_t stride = size_t(img.width) * img.channels;
  for (int y = 0; y < img.height; ++y)
    std::copy_n(rows.begin() + size_t(y) * stride, stride, img.pixels.begin() + size_t(img.height - 1 - y) * stride);
  return img;
}

bool save_png(const std::filesystem::path& path, const Image& img, std::string* error, int bits) {
  return write_image(path, img, bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8, {}, error, true);
}

bool save_tiff(const std::filesystem::path& path, const Image& img, std::string* error, int bits) {
  return write_image(path, img, bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16, {}, error, true);
}

bool save_exr(const std::filesystem::path& path, const Image& img, const std::vector<std::string>& names,
              std::string* error, bool half) {
  return write_image(path, img, half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT, names, error, false);
}

}  // namespace relief
