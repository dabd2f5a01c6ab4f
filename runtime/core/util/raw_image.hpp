// Raw float images ("RELIEFRAW 1\nW H C\n" then W*H*C little-endian floats, rows in GL order): how height
// maps travel to the GPU machine, whose binaries carry no image library.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

#include "core/util/image.hpp"

namespace relief {
bool save_raw(const std::filesystem::path& path, const Image& img, std::string* error);
std::optional<Image> load_raw(const std::filesystem::path& path, std::string* error);
}  // namespace relief
