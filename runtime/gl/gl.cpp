#include "gl/gl.hpp"

#include <vector>

namespace relief::gl {

namespace detail {
void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void delete_texture(GLuint id) { glDeleteTextures(1, &id); }
void delete_framebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void delete_renderbuffer(GLuint id) { glDeleteRenderbuffers(1, &id); }
void delete_query(GLuint id) { glDeleteQueries(1, &id); }
void delete_shader(GLuint id) { glDeleteShader(id); }
void delete_program(GLuint id) { glDeleteProgram(id); }
}  // namespace detail

Buffer make_buffer() {
  GLuint id = 0;
  glCreateBuffers(1, &id);
  return Buffer(id);
}
VertexArray make_vertex_array() {
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  return VertexArray(id);
}
Texture make_texture(GLenum target) {
  GLuint id = 0;
  glCreateTextures(target, 1, &id);
  return Texture(id);
}
Framebuffer make_framebuffer() {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  return Framebuffer(id);
}
Renderbuffer make_renderbuffer() {
  GLuint id = 0;
  glCreateRenderbuffers(1, &id);
  return Renderbuffer(id);
}
Query make_query(GLenum target) {
  GLuint id = 0;
  glCreateQueries(target, 1, &id);
  return Query(id);
}

std::optional<Shader> compile_shader(GLenum stage, const std::string& source, std::string* log) {
  Shader s(glCreateShader(stage));
  const char* text = source.c_str();
  glShaderSource(s.id(), 1, &text, nullptr);
  glCompileShader(s.id());
  GLint ok = 0, len = 0;
  glGetShaderiv(s.id(), GL_COMPILE_STATUS, &ok);
  glGetShaderiv(s.id(), GL_INFO_LOG_LENGTH, &len);
  if (log) {
    std::vector<char> buf(std::max(len, 1));
    glGetShaderInfoLog(s.id(), static_cast<GLsizei>(buf.size()), nullptr, buf.data());
    *log = buf.data();
  }
  if (!ok) return std::nullopt;
  return s;
}

std::optional<Program> link_program(const Shader& vs, const Shader& fs, std::string* log) {
  Program p(glCreateProgram());
  glAttachShader(p.id(), vs.id());
  glAttachShader(p.id(), fs.id());
  glLinkProgram(p.id());
  GLint ok = 0, len = 0;
  glGetProgramiv(p.id(), GL_LINK_STATUS, &ok);
  glGetProgramiv(p.id(), GL_INFO_LOG_LENGTH, &len);
  if (log) {
    std::vector<char> buf(std::max(len, 1));
    glGetProgramInfoLog(p.id(), static_cast<GLsizei>(buf.size()), nullptr, buf.data());
    *log = buf.data();
  }
  glDetachShader(p.id(), vs.id());
  glDetachShader(p.id(), fs.id());
  if (!ok) return std::nullopt;
  return p;
}

TimerQuery::TimerQuery() : query_(make_query(GL_TIME_ELAPSED)) {}
void TimerQuery::begin() { glBeginQuery(GL_TIME_ELAPSED, query_.id()); }
void TimerQuery::end() { glEndQuery(GL_TIME_ELAPSED); }
double TimerQuery::milliseconds() {
  GLuint64 ns = 0;
  glGetQueryObjectui64v(query_.id(), GL_QUERY_RESULT, &ns);
  return static_cast<double>(ns) * 1e-6;
}

std::string errors() {
  std::string out;
  for (int i = 0; i < 16; ++i) {
    GLenum e = glGetError();
    if (e == GL_NO_ERROR) break;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s0x%04x", out.empty() ? "" : " ", e);
    out += buf;
  }
  return out;
}

}  // namespace relief::gl
