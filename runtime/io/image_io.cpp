#include "io/image_io.hpp"

#include <map>
#include <set>

#include "core/model/registry.hpp"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <cmath>
#include <system_error>
#include <vector>

namespace relief {

namespace {

std::string oiio_error(std::string msg) {
  // Keep the first line: OIIO repeats context on later lines.
  auto nl = msg.find('\n');
  if (nl != std::string::npos) msg.resize(nl);
  return msg.empty() ? "unknown error" : msg;
}

// The first 64 KiB of a file (all of it when shorter; empty when it cannot be read): what the format and
// size checks below look at, read once.
std::vector<unsigned char> read_head(const std::filesystem::path& path) {
  std::vector<unsigned char> head(65536);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return {};
  head.resize(std::fread(head.data(), 1, head.size(), f));
  std::fclose(f);
  return head;
}

// The OpenImageIO format name for a file, from its signature; "" when it is none Relief reads.
std::string sniff_format(const std::vector<unsigned char>& head, const std::filesystem::path& path) {
  const size_t n = head.size();
  auto starts = [&](const char* sig, size_t len) { return n >= len && std::memcmp(head.data(), sig, len) == 0; };
  if (starts("\x89PNG\r\n\x1a\n", 8)) return "png";
  if (starts("\x76\x2f\x31\x01", 4)) return "openexr";
  if (starts("II*\0", 4) || starts("MM\0*", 4) || starts("II+\0", 4) || starts("MM\0+", 4)) return "tiff";
  if (starts("\xff\xd8\xff", 3)) return "jpeg";
  if (starts("#?RADIANCE", 10) || starts("#?RGBE", 6)) return "hdr";
  if (starts("BM", 2)) return "bmp";
  std::string ext = path.extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".tga") return "targa";
  return {};
}

// Image dimensions read from the header itself, before a decoder allocates anything for them: PNG's IHDR and
// OpenEXR's dataWindow (whose decoder can spend seconds and gigabytes on a hostile header). True with
// *w, *h set when found; false with *why set when the header is malformed or of a kind Relief refuses.
bool header_size(const std::vector<unsigned char>& head, const std::string& format, long long* w, long long* h,
                 std::string* why) {
  const size_t n = head.size();
  auto u32be = [&](size_t at) { return (long long)head[at] << 24 | head[at + 1] << 16 | head[at + 2] << 8 | head[at + 3]; };
  auto i32le = [&](size_t at) { return (int32_t)(uint32_t(head[at]) | uint32_t(head[at + 1]) << 8 | uint32_t(head[at + 2]) << 16 | uint32_t(head[at + 3]) << 24); };
  *w = *h = -1;
  if (format == "png") {
    if (n < 24 || std::memcmp(&head[12], "IHDR", 4) != 0) return *why = "no PNG header", false;
    *w = u32be(16);
    *h = u32be(20);
    return true;
  }
  if (format == "openexr") {
    if (n < 8) return *why = "truncated OpenEXR header", false;
    uint32_t version = uint32_t(i32le(4));
    if (version & 0x800) return *why = "deep OpenEXR data is not an image", false;
    if (version & 0x1000) return *why = "multi-part OpenEXR files are not read (write a single part)", false;
    size_t at = 8;
    while (at < n) {
      size_t name_end = at;
      while (name_end < n && head[name_end]) ++name_end;
      if (name_end >= n) break;
      std::string name(reinterpret_cast<const char*>(&head[at]), name_end - at);
      if (name.empty()) break;  // end of the header
      size_t type_end = name_end + 1;
      while (type_end < n && head[type_end]) ++type_end;
      if (type_end + 5 > n) break;
      int32_t size = i32le(type_end + 1);
      size_t value = type_end + 5;
      if (size < 0 || value + size_t(size) > n) break;
      if (name == "dataWindow" && size == 16) {
        long long x0 = i32le(value), y0 = i32le(value + 4), x1 = i32le(value + 8), y1 = i32le(value + 12);
        *w = x1 - x0 + 1;
        *h = y1 - y0 + 1;
        return true;
      }
      at = value + size_t(size);
    }
    return *why = "malformed OpenEXR header (no readable dataWindow in its first 64 KiB)", false;
  }
  return true;  // other formats: their decoders report the size, checked after opening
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
  if (!names.empty()) {
    spec.channelnames = names;
    // OpenEXR stores its channel list sorted by name, whatever order they are written in: the order meant is
    // kept in an attribute (readers should look channels up by name).
    std::string order;
    for (const auto& n : names) order += (order.empty() ? "" : " ") + n;
    spec.attribute("relief:channel_order", order);
  }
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
  // Only the formats Relief documents, chosen by the file's first bytes (TGA, which has no signature, by its
  // extension): OpenImageIO would otherwise try every plugin it has on a file that fails, which widens what
  // a downloaded texture can reach and is slow on garbage.
  const std::vector<unsigned char> head = read_head(path);
  std::string format = sniff_format(head, path);
  if (format.empty())
    return fail("not a readable image (corrupt or unsupported format): not PNG, OpenEXR, TIFF, JPEG, Radiance HDR, BMP or TGA");
  long long hw = -1, hh = -1;
  std::string why;
  if (!header_size(head, format, &hw, &hh, &why)) return fail("not a readable image (corrupt or unsupported format): " + why);
  if (hw >= 0 && (hw <= 0 || hh <= 0)) return fail("unsupported image size " + std::to_string(hw) + "x" + std::to_string(hh));
  if (hw > limits.max_side || hh > limits.max_side || (hw > 0 && hh > 0 && hw * hh > limits.max_pixels))
    return fail("image is " + std::to_string(hw) + "x" + std::to_string(hh) + ", over the limit of " +
                std::to_string(limits.max_side) + " per side and " + std::to_string(limits.max_pixels) + " pixels");
  // Channels are data (heights, normals, masks), not colour with alpha: read them unpremultiplied.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::create(format);
  OIIO::ImageSpec opened;
  if (!in || !in->open(path.string(), opened, config))
    return fail("not a readable image (corrupt or unsupported format): " +
                oiio_error(in ? in->geterror() : OIIO::geterror()));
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
  // The export's rule (package.cpp): OpenEXR and float files as float, other files as 8 or 16 bits a channel.
  bool is_float = format == "openexr" || spec.format.basetype == OIIO::TypeDesc::FLOAT ||
                  spec.format.basetype == OIIO::TypeDesc::HALF || spec.format.basetype == OIIO::TypeDesc::DOUBLE;
  img.bits = is_float ? 32 : spec.format.size() > 1 ? 16 : 8;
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

std::optional<ImageFileInfo> read_image_info(const std::filesystem::path& path, std::string* error) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) {
    if (error) *error = path.string() + ": cannot read the image header: " + oiio_error(OIIO::geterror());
    return std::nullopt;
  }
  const OIIO::ImageSpec& spec = in->spec();
  ImageFileInfo info;
  info.format = in->format_name();
  info.width = spec.width;
  info.height = spec.height;
  info.channels = spec.nchannels;
  info.bits = int(spec.format.size()) * 8;
  info.is_float = spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF ||
                  spec.format.basetype == OIIO::TypeDesc::DOUBLE;
  in->close();
  return info;
}

std::string quantisation_warning(const std::filesystem::path& path) {
  std::vector<unsigned char> head = read_head(path);
  std::string format = sniff_format(head, path);
  if (format == "jpeg")
    return "a JPEG height map: its lossy 8-bit blocks become bumps and terraces at grazing angles; use a 16-bit "
           "PNG, TIFF or an EXR";
  if (format.empty() || format == "openexr" || format == "hdr") return "";  // float formats
  if (format == "png" && head.size() > 24) {
    if (head[24] > 8) return "";
  } else if (format == "bmp" || format == "targa") {
    // 8 bits a channel: fall through to the warning
  } else if (auto in = OIIO::ImageInput::open(path.string())) {  // TIFF: its sample format
    OIIO::TypeDesc t = in->spec().format;
    in->close();
    if (t.basetype != OIIO::TypeDesc::UINT8 && t.basetype != OIIO::TypeDesc::INT8) return "";
  } else {
    return "";
  }
  return "an 8-bit height map: 256 levels terrace at grazing angles (steps of 1/255 of the depth); use a 16-bit "
         "PNG, TIFF or an EXR";
}

std::vector<QuantisedHeight> quantised_height_warnings(const Graph& g) {
  std::vector<QuantisedHeight> out;
  std::set<int> nodes;
  std::map<std::string, std::string> by_file;  // each file's header read once
  for (const Link& l : g.links) {
    const Node* to = g.find(l.to.node);
    const Node* from = g.find(l.from.node);
    const NodeType* tt = to ? Registry::instance().find(to->type) : nullptr;
    if (!tt || tt->family != Family::Height || l.to.port != "map" || !from || !nodes.insert(from->id).second) continue;
    const Value* file = g.param(*from, "file");
    if (!file || file->kind != ParamKind::Texture) continue;
    auto it = by_file.find(file->str);
    if (it == by_file.end()) it = by_file.emplace(file->str, quantisation_warning(g.resolve(file->str))).first;
    if (!it->second.empty()) out.push_back({from->id, file->str, it->second});
  }
  return out;
}

}  // namespace relief
