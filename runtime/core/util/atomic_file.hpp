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
// Whether `p` lies inside the folder `dir` (both made absolute, symbolic links resolved as far as they exist).
bool path_inside(const std::filesystem::path& p, const std::filesystem::path& dir);
// Copies `src` into the folder `dir` (made when missing) under its own name: an equal file already there is reused,
// another of that name gives the copy a new one (NAME-2.EXT, NAME-3.EXT, ...). Returns the copy's path, with
// *written set when a file was made; on failure an empty path and *error (naming the folder, or both files).
std::filesystem::path copy_into_folder(const std::filesystem::path& src, const std::filesystem::path& dir, bool* written,
                                       std::string* error);

}  // namespace relief
