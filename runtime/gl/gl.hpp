// A thin GL layer: move-only RAII owners for GL objects (copy deleted, move noexcept; a default-built
// or moved-from owner holds 0 and deletes nothing), and compile/link helpers returning the driver's log.
#pragma once
#include <GL/gl.h>
#include <GL/glext.h>

#include <optional>
#include <string>
#include <utility>

namespace relief::gl {

template <void (*Destroy)(GLuint)>
class Object {
 public:
  Object() noexcept = default;
  explicit Object(GLuint id) noexcept : id_(id) {}
  ~Object() { reset(); }
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;
  Object(Object&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Object& operator=(Object&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  GLuint id() const noexcept { return id_; }
  explicit operator bool() const noexcept { return id_ != 0; }
  void reset() noexcept {
    if (id_) Destroy(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

namespace detail {
void delete_buffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_texture(GLuint id);
void delete_framebuffer(GLuint id);
void delete_renderbuffer(GLuint id);
void delete_query(GLuint id);
void delete_shader(GLuint id);
void delete_program(GLuint id);
}  // namespace detail

using Buffer = Object<detail::delete_buffer>;
using VertexArray = Object<detail::delete_vertex_array>;
using Texture = Object<detail::delete_texture>;
using Framebuffer = Object<detail::delete_framebuffer>;
using Renderbuffer = Object<detail::delete_renderbuffer>;
using Query = Object<detail::delete_query>;
using Shader = Object<detail::delete_shader>;
using Program = Object<detail::delete_program>;

Buffer make_buffer();
VertexArray make_vertex_array();
Texture make_texture(GLenum target);
Framebuffer make_framebuffer();
Renderbuffer make_renderbuffer();
Query make_query(GLenum target);

// Compiles one stage; on failure returns nothing and puts the driver's log in *log.
std::optional<Shader> compile_shader(GLenum stage, const std::string& source, std::string* log);
std::optional<Program> link_program(const Shader& vs, const Shader& fs, std::string* log);

// GPU time of the commands between begin() and end(), from a GL_TIME_ELAPSED query.
class TimerQuery {
 public:
  TimerQuery();
  void begin();
  void end();
  double milliseconds();  // waits for the result
 private:
  Query query_;
};

// Drains glGetError; returns "" or the names of the errors seen.
std::string errors();

}  // namespace relief::gl
