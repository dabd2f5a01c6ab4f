// Raw float images ("RELIEFRAW 1\nW H C BITS\n" then W*H*C little-endian floats, rows in GL order; BITS is
// Image::bits, the precision the texture is sampled in, 32 when absent): how height maps travel to the GPU
// machine, whose binaries carry no image library.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

#include "core/util/image.hpp"

namespace relief {
bool save_raw(const std::filesystem::path& path, const Image& img, std::string* error);
std::optional<Image> load_raw(const std::filesystem::path& path, std::string* error);
}  // namespace relief
