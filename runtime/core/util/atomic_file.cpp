#include "core/util/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace relief {

namespace {
std::string errno_text() { return std::strerror(errno); }
}

bool write_file_atomic(const std::filesystem::path& path, std::string_view content, std::string* error) {
  std::filesystem::path dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  std::string tmp = (dir / ("." + path.filename().string() + ".tmp-XXXXXX")).string();
  int fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    if (error) *error = path.string() + ": cannot create a temporary file in " + dir.string() + ": " + errno_text();
    return false;
  }
  auto fail = [&](const std::string& what) {
    if (error) *error = path.string() + ": " + what + ": " + errno_text();
    ::close(fd);
    ::unlink(tmp.c_str());
    return false;
  };
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("write failed");
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) return fail("flush failed");
  // mkstemp creates 0600: keep the replaced file's mode, or give a new file the usual 0666 & ~umask.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    ::fchmod(fd, st.st_mode & 07777);
  } else {
    mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
  }
  if (::close(fd) != 0) {
    if (error) *error = path.string() + ": close failed: " + errno_text();
    ::unlink(tmp.c_str());
    return false;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = path.string() + ": rename failed: " + errno_text();
    ::unlink(tmp.c_str());
    return false;
  }
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return true;
}

bool path_inside(const std::filesystem::path& p, const std::filesystem::path& dir) {
  std::error_code ec;
  auto a = std::filesystem::weakly_canonical(p, ec);
  if (ec) return false;
  auto b = std::filesystem::weakly_canonical(dir, ec);
  if (ec) return false;
  auto rel = a.lexically_relative(b);
  return !rel.empty() && *rel.begin() != "..";
}

std::filesystem::path copy_into_folder(const std::filesystem::path& src, const std::filesystem::path& dir, bool* written,
                                       std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::string a, b;
  *written = false;
  if (fs::create_directories(dir, ec); ec || !fs::is_directory(dir, ec)) {
    if (error) *error = "cannot create the folder " + dir.string() + ": " + (ec ? ec.message() : "a file of that name is in the way");
    return {};
  }
  if (!read_file(src, &a, error)) return {};
  fs::path dst = dir / src.filename();
  for (int k = 2; fs::exists(dst, ec) && !(read_file(dst, &b, nullptr) && a == b); ++k)
    dst = dir / (src.stem().string() + "-" + std::to_string(k) + src.extension().string());
  if (fs::exists(dst, ec)) return dst;
  if (!fs::copy_file(src, dst, ec)) {
    if (error) *error = "cannot copy " + src.string() + " to " + dst.string() + ": " + ec.message();
    return {};
  }
  *written = true;
  return dst;
}

bool read_file(const std::filesystem::path& path, std::string* content, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (error) *error = path.string() + ": cannot open: " + errno_text();
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    if (error) *error = path.string() + ": read failed";
    return false;
  }
  *content = ss.str();
  return true;
}

}  // namespace relief
