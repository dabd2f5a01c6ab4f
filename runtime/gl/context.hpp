// A headless OpenGL 4.5 core context through EGL, with no window: the NVIDIA driver through
// EGL_PLATFORM_DEVICE_EXT, Mesa (llvmpipe on CPU-only machines) through EGL_PLATFORM_SURFACELESS_MESA.
#pragma once
#include <memory>
#include <string>

namespace relief::gl {

class HeadlessContext {
 public:
  // Makes the context current on this thread. On failure returns null and says, in *error, what is
  // missing and how to install it. RELIEF_EGL_PLATFORM=device|surfaceless picks one platform.
  static std::unique_ptr<HeadlessContext> create(std::string* error);
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  std::string renderer() const;  // GL_RENDERER
  std::string version() const;   // GL_VERSION
  std::string platform() const { return platform_; }
  bool is_software() const;      // llvmpipe / softpipe: time with glFinish + a clock, not timer queries

 private:
  HeadlessContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string platform_;
};

}  // namespace relief::gl
