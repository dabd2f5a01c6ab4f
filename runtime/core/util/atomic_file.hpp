// Writing files so that a failure never loses the previous version: temporary file, flush, rename.
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

namespace relief {

// Writes `content` to `path` atomically. On failure returns false, sets `error` (naming the file) and
// leaves any existing file untouched.
bool write_file_atomic(const std::filesystem::path& path, std::string_view content, std::string* error);
bool read_file(const std::filesystem::path& path, std::string* content, std::string* error);

}  // namespace relief
