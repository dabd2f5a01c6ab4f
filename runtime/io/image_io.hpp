// Image files through OpenImageIO: PNG (8/16-bit), TIFF, EXR (half/float) and whatever else it reads,
// 1-4 channels, converted to float. Rows are flipped into GL order (see core/util/image.hpp).
#pragma once
#include <utility>
#include <vector>

#include "core/model/graph.hpp"
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/util/image.hpp"

namespace relief {

struct ImageLimits {
  long long max_pixels = 8192LL * 8192LL;  // larger images are refused with a message
  int max_side = 16384;
};

// On failure returns nothing and sets *error to a message that names the file.
std::optional<Image> load_image(const std::filesystem::path& path, std::string* error, const ImageLimits& limits = {});

// For a height map: "" when it keeps fine steps, else what its quantisation does (8-bit: 256 levels terrace
// at grazing angles; JPEG: block artefacts become bumps) and what to use instead. Reads only the header.
std::string quantisation_warning(const std::filesystem::path& path);
// The same for every height map of a material: each texture node that feeds a height node's map input with few
// levels, with its file (as written) and the warning. The commands print one line per file; the editor marks
// every such node.
struct QuantisedHeight {
  int node = -1;
  std::string file;
  std::string warning;
};
std::vector<QuantisedHeight> quantised_height_warnings(const Graph& g);

// What an image file holds, from its header: its container ("png", "openexr", ...), size, channels and sample type.
struct ImageFileInfo {
  std::string format;
  int width = 0, height = 0, channels = 0;
  int bits = 8;         // bits per channel
  bool is_float = false;
};
std::optional<ImageFileInfo> read_image_info(const std::filesystem::path& path, std::string* error);

// Writers go through a temporary file and a rename, so a failure leaves an existing file intact.
// PNG: 8 or 16 bits, values clamped to [0, 1]. EXR: float (or half) channels with the given names.
bool save_png(const std::filesystem::path& path, const Image& img, std::string* error, int bits = 8);
bool save_exr(const std::filesystem::path& path, const Image& img, const std::vector<std::string>& channel_names,
              std::string* error, bool half = false);
bool save_tiff(const std::filesystem::path& path, const Image& img, std::string* error, int bits = 16);

}  // namespace relief
