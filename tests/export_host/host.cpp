// A host program written only against an export package and docs/EXPORT.md: no Relief library, no Relief
// header. It reads the manifest, builds the reference scene's mesh, loads the package's textures and baked EXR
// files, renders one target through EGL (GL 4.5 core, OpenGL ES 3.0, or SPIR-V through GL_ARB_gl_spirv) and
// compares the image with `relief render`'s. With --caster it also renders the shadow caster from a light and
// checks that the depths it writes lie on the height field.
//
//   relief-export-host PACKAGE --target glsl450|gles300|spirv -o OUT.png [--compare REF.png] [--caster | --flat-caster]
// (--flat-caster: the caster check's control, with the displacement's offset taken out; GLSL targets only).
//
// Exit status: 0 when the image matches (mean absolute difference at most 0.01/255 away from the mesh's edges) and the
// caster check passes, 1 when not, 2 on a usage or setup error.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

[[noreturn]] void die(const std::string& msg) {
  std::fprintf(stderr, "relief-export-host: %s\n", msg.c_str());
  std::exit(2);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) die(p.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Image {
  int w = 0, h = 0, c = 0;
  std::vector<float> px;  // rows in GL order after load(): row 0 is v = 0
};

// Every image file of the package is stored top row first; texel row 0 is the file's last row (manifest
// conventions.texture_rows): flip on load.
Image load(const fs::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) die(p.string() + ": cannot open: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Image img{spec.width, spec.height, spec.nchannels, {}};
  img.px.resize(size_t(img.w) * img.h * img.c);
  if (!in->read_image(0, 0, 0, img.c, OIIO::TypeDesc::FLOAT, img.px.data())) die(p.string() + ": cannot read: " + in->geterror());
  in->close();
  std::vector<float> flipped(img.px.size());
  size_t row = size_t(img.w) * img.c;
  for (int y = 0; y < img.h; ++y) std::memcpy(&flipped[size_t(y) * row], &img.px[size_t(img.h - 1 - y) * row], row * sizeof(float));
  img.px = std::move(flipped);
  return img;
}

PFNGLSPECIALIZESHADERPROC pglSpecializeShader = nullptr;

// Ends the program with the object's info log when its status is false.
void check_shader(GLuint s, const std::string& what) {
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok) return;
  char log[4096] = "";
  glGetShaderInfoLog(s, sizeof log, nullptr, log);
  die(what + ": " + log);
}

GLuint compile(GLenum stage, const std::string& text, const std::string& name) {
  GLuint s = glCreateShader(stage);
  const char* t = text.c_str();
  glShaderSource(s, 1, &t, nullptr);
  glCompileShader(s);
  check_shader(s, name + ": does not compile");
  return s;
}

// spec: the target's specialization_constants; a module listed there gets constant 0 (RELIEF_DEPTH_ZERO_TO_ONE)
// set to false: GL's clip depth is [-1, 1].
GLuint load_spirv(GLenum stage, const fs::path& root, const std::string& rel, const json& spec) {
  std::string bytes = read_text(root / rel);
  GLuint s = glCreateShader(stage);
  glShaderBinary(1, &s, GL_SHADER_BINARY_FORMAT_SPIR_V_ARB, bytes.data(), GLsizei(bytes.size()));
  std::vector<GLuint> index, value;
  for (const auto& c : spec)
    for (const auto& mod : c["modules"])
      if (mod == rel) {
        index.push_back(c["id"].get<GLuint>());
        value.push_back(0);
      }
  pglSpecializeShader(s, "main", GLuint(index.size()), index.data(), value.data());
  check_shader(s, (root / rel).string() + ": does not specialize");
  return s;
}

GLuint link(GLuint vs, GLuint fs_, const std::string& name) {
  GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs_);
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    die(name + ": does not link: " + log);
  }
  return p;
}

std::vector<float> numbers(const json& v) {
  if (v.is_array()) {
    std::vector<float> out;
    for (const auto& x : v) out.push_back(x.get<float>());
    return out;
  }
  if (v.is_boolean()) return {v.get<bool>() ? 1.0f : 0.0f};
  return {v.get<float>()};
}

// The reference scene's plane (manifest reference.mesh).
struct Mesh {
  std::vector<float> vertices;  // position 3, normal 3, uv 2, tangent 4
  std::vector<uint32_t> indices;
};
Mesh plane(int cells, float size) {
  Mesh m;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      float u = float(i) / cells, v = float(j) / cells;
      float vx[] = {(u - 0.5f) * size, (v - 0.5f) * size, 0, 0, 0, 1, u, v, 1, 0, 0, 1};
      m.vertices.insert(m.vertices.end(), std::begin(vx), std::end(vx));
    }
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      uint32_t a = j * (cells + 1) + i, b = a + 1, c = a + cells + 1, d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  return m;
}

GLuint upload_mesh(const Mesh& m, const json& attributes) {
  GLuint vao, vbo, ibo;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(1, &vbo);
  glBindBuffer(GL_ARRAY_BUFFER, vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(m.vertices.size() * sizeof(float)), m.vertices.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(uint32_t)), m.indices.data(), GL_STATIC_DRAW);
  const std::map<std::string, std::pair<int, int>> layout = {
      {"a_position", {0, 3}}, {"a_normal", {3, 3}}, {"a_uv", {6, 2}}, {"a_tangent", {8, 4}}};
  for (const auto& a : attributes) {
    auto [offset, n] = layout.at(a["name"].get<std::string>());
    GLuint loc = a["location"].get<GLuint>();
    glEnableVertexAttribArray(loc);
    glVertexAttribPointer(loc, n, GL_FLOAT, GL_FALSE, 12 * sizeof(float), reinterpret_cast<void*>(offset * sizeof(float)));
  }
  return vao;
}

GLenum internal_format(const std::string& name) {
  static const std::map<std::string, GLenum> k = {
      {"R8", GL_R8},       {"RG8", GL_RG8},       {"RGB8", GL_RGB8},       {"RGBA8", GL_RGBA8},
      {"R16", GL_R16},     {"RG16", GL_RG16},     {"RGB16", GL_RGB16},     {"RGBA16", GL_RGBA16},
      {"R32F", GL_R32F},   {"RG32F", GL_RG32F},   {"RGB32F", GL_RGB32F},   {"RGBA32F", GL_RGBA32F}};
  auto it = k.find(name);
  if (it == k.end()) die("unknown internal format " + name);
  return it->second;
}
GLenum pixel_format(int c) { return c == 1 ? GL_RED : c == 2 ? GL_RG : c == 3 ? GL_RGB : GL_RGBA; }

// One sampler's texture, as its manifest entry says: format, filter, mips, wrap, swizzle; baked data as
// one level of floats, nearest, clamped (3D with `layers` for sampler3D).
GLuint upload_texture(const fs::path& root, const json& s, bool es) {
  Image img = load(root / s["file"].get<std::string>());
  const json& f = s["format"];
  GLenum internal = internal_format(f[es ? (f.contains("gles_internal_format") ? "gles_internal_format" : "gl_internal_format") : "gl_internal_format"].get<std::string>());
  bool is3d = s["type"] == "sampler3D";
  GLenum target = is3d ? GL_TEXTURE_3D : GL_TEXTURE_2D;
  GLuint t;
  glGenTextures(1, &t);
  glBindTexture(target, t);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  bool unorm = internal == GL_R8 || internal == GL_RG8 || internal == GL_RGB8 || internal == GL_RGBA8;
  // An internal format with more channels than the file (GLES: RGB floats go up as RGBA32F): pad with alpha 1.
  int want = internal == GL_RGBA32F || internal == GL_RGBA8 || internal == GL_RGBA16 ? 4 : img.c;
  if (want > img.c) {
    std::vector<float> padded(size_t(img.w) * img.h * want, 1.0f);
    for (size_t i = 0; i < size_t(img.w) * img.h; ++i)
      for (int k = 0; k < img.c; ++k) padded[i * want + k] = img.px[i * img.c + k];
    img.px = std::move(padded);
    img.c = want;
  }
  std::vector<unsigned char> bytes;
  const void* data = img.px.data();
  GLenum type = GL_FLOAT;
  if (unorm) {  // 8-bit files as bytes (ES 3.0 takes UNORM8 formats from GL_UNSIGNED_BYTE only)
    bytes.resize(img.px.size());
    for (size_t i = 0; i < img.px.size(); ++i) bytes[i] = static_cast<unsigned char>(std::lround(std::clamp(img.px[i], 0.0f, 1.0f) * 255.0f));
    data = bytes.data();
    type = GL_UNSIGNED_BYTE;
  }
  if (is3d) {
    int layers = s["baked"]["layers"].get<int>();
    glTexImage3D(target, 0, GLint(internal), img.w, img.h / layers, layers, 0, pixel_format(img.c), type, data);
    glTexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  } else {
    glTexImage2D(target, 0, GLint(internal), img.w, img.h, 0, pixel_format(img.c), type, data);
  }
  auto filter = [](const std::string& f) {
    return f == "nearest" ? GL_NEAREST : f == "linear" ? GL_LINEAR : GL_LINEAR_MIPMAP_LINEAR;
  };
  if (s["mips"] == "generate") glGenerateMipmap(target);
  else glTexParameteri(target, GL_TEXTURE_MAX_LEVEL, 0);
  std::string w = s["wrap"].get<std::string>();
  GLenum wrap = w == "clamp" ? GL_CLAMP_TO_EDGE : w == "mirror" ? GL_MIRRORED_REPEAT : GL_REPEAT;
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, filter(s["filter"]["min"]));
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, filter(s["filter"]["mag"]));
  glTexParameteri(target, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(target, GL_TEXTURE_WRAP_T, wrap);
  if (f.value("swizzle", std::string()) == "rrr1") {
    glTexParameteri(target, GL_TEXTURE_SWIZZLE_G, GL_RED);
    glTexParameteri(target, GL_TEXTURE_SWIZZLE_B, GL_RED);
  }
  return t;
}

// The value at a dotted path of keys ("camera.view_proj") inside `root`; a missing key is a setup error naming it.
const json& at_path(const json& root, const std::string& path, const fs::path& manifest) {
  const json* v = &root;
  std::stringstream keys(path);
  for (std::string k; std::getline(keys, k, '.');) {
    if (!v->is_object() || !v->contains(k)) die(manifest.string() + ": no " + path + " (key " + k + ")");
    v = &(*v)[k];
  }
  return *v;
}

struct Scene {
  std::vector<float> model, view_proj, normal_matrix, camera_pos, light_dir;
  float world_per_uv = 1;
};

void set_uniform(GLuint prog, const std::string& name, const std::string& type, const std::vector<float>& v) {
  GLint loc = glGetUniformLocation(prog, name.c_str());
  if (loc < 0) return;
  if (type == "float") glUniform1f(loc, v[0]);
  else if (type == "int" || type == "bool") glUniform1i(loc, GLint(std::lround(v[0])));
  else if (type == "vec2") glUniform2fv(loc, 1, v.data());
  else if (type == "vec3") glUniform3fv(loc, 1, v.data());
  else if (type == "vec4") glUniform4fv(loc, 1, v.data());
  else if (type == "mat3") glUniformMatrix3fv(loc, 1, GL_FALSE, v.data());
  else if (type == "mat4") glUniformMatrix4fv(loc, 1, GL_FALSE, v.data());
}

// A std140 block from the manifest's layout (targets.spirv.blocks): members at their offsets; mat3 columns padded.
GLuint make_block(const json& block, const std::map<std::string, std::vector<float>>& values) {
  std::vector<unsigned char> data(block["size"].get<size_t>(), 0);
  for (const auto& m : block["members"]) {
    auto it = values.find(m["name"].get<std::string>());
    if (it == values.end()) die("no value for block member " + m["name"].get<std::string>());
    const std::vector<float>& v = it->second;
    size_t off = m["offset"].get<size_t>();
    std::string type = m["type"];
    if (type == "int" || type == "bool") {
      int32_t x = int32_t(std::lround(v[0]));
      std::memcpy(&data[off], &x, 4);
    } else if (type == "mat3") {
      for (int c = 0; c < 3; ++c) std::memcpy(&data[off + 16 * c], &v[3 * c], 12);
    } else {
      std::memcpy(&data[off], v.data(), v.size() * sizeof(float));
    }
  }
  GLuint ubo;
  glGenBuffers(1, &ubo);
  glBindBuffer(GL_UNIFORM_BUFFER, ubo);
  glBufferData(GL_UNIFORM_BUFFER, GLsizeiptr(data.size()), data.data(), GL_STATIC_DRAW);
  glBindBufferBase(GL_UNIFORM_BUFFER, block["binding"].get<GLuint>(), ubo);
  return ubo;
}

bool write_png(const fs::path& p, int w, int h, const std::vector<unsigned char>& rgb_bottom_up) {
  std::vector<unsigned char> top(rgb_bottom_up.size());
  for (int y = 0; y < h; ++y) std::memcpy(&top[size_t(y) * w * 3], &rgb_bottom_up[size_t(h - 1 - y) * w * 3], size_t(w) * 3);
  auto out = OIIO::ImageOutput::create(p.string());
  if (!out) return false;
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  if (!out->open(p.string(), spec)) return false;
  bool ok = out->write_image(OIIO::TypeDesc::UINT8, top.data());
  out->close();
  return ok;
}

std::vector<float> mat4_inverse(const std::vector<float>& m) {
  // Gauss-Jordan on a column-major 4x4.
  double a[4][8];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      a[r][c] = m[c * 4 + r];
      a[r][c + 4] = r == c;
    }
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
    std::swap(a[c], a[p]);
    double d = a[c][c];
    for (double& x : a[c]) x /= d;
    for (int r = 0; r < 4; ++r)
      if (r != c) {
        double f = a[r][c];
        for (int k = 0; k < 8; ++k) a[r][k] -= f * a[c][k];
      }
  }
  std::vector<float> out(16);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[c * 4 + r] = float(a[r][c + 4]);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path root, out, compare;
  std::string target;
  bool caster = false, flat_caster = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) die(a + " needs a value");
      return argv[++i];
    };
    if (a == "--target") target = next();
    else if (a == "-o") out = next();
    else if (a == "--compare") compare = next();
    else if (a == "--caster") caster = true;
    else if (a == "--flat-caster") caster = flat_caster = true;  // the check's control: the caster without its offset
    else if (root.empty()) root = a;
    else die("unexpected argument " + a);
  }
  if (root.empty() || out.empty() || (target != "glsl450" && target != "gles300" && target != "spirv"))
    die("usage: relief-export-host PACKAGE --target glsl450|gles300|spirv -o OUT.png [--compare REF.png] [--caster]");
  fs::path manifest_path;
  for (const auto& e : fs::directory_iterator(root))
    if (e.path().extension() == ".json" && e.path().string().find(".schema.json") == std::string::npos) manifest_path = e.path();
  if (manifest_path.empty()) die(root.string() + ": no manifest");
  json m = json::parse(read_text(manifest_path));
  if (m["format"] != "relief-export" || m["version"] != 2) die(manifest_path.string() + ": not a version 2 Relief export manifest");
  if (!m["targets"].contains(target)) die(manifest_path.string() + ": no " + target + " target");
  const json& T = m["targets"][target];
  const bool es = target == "gles300", spirv = target == "spirv";

  // EGL, surfaceless: GL 4.5 core, or OpenGL ES 3.0.
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  EGLDisplay dpy = get_display ? get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr) : EGL_NO_DISPLAY;
  if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, nullptr, nullptr)) {
    dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (!eglInitialize(dpy, nullptr, nullptr)) die("no EGL display");
  }
  eglBindAPI(es ? EGL_OPENGL_ES_API : EGL_OPENGL_API);
  EGLint cfg_attrs[] = {EGL_RENDERABLE_TYPE, es ? EGL_OPENGL_ES3_BIT : EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig cfg;
  EGLint n = 0;
  eglChooseConfig(dpy, cfg_attrs, &cfg, 1, &n);
  EGLint gl_attrs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLint es_attrs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, n ? cfg : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, es ? es_attrs : gl_attrs);
  if (ctx == EGL_NO_CONTEXT || !eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) die("cannot make a context current");
  std::printf("%s: %s, %s\n", target.c_str(), glGetString(GL_VERSION), glGetString(GL_RENDERER));
  if (spirv) {
    pglSpecializeShader = reinterpret_cast<PFNGLSPECIALIZESHADERPROC>(eglGetProcAddress("glSpecializeShader"));
    if (!pglSpecializeShader) pglSpecializeShader = reinterpret_cast<PFNGLSPECIALIZESHADERPROC>(eglGetProcAddress("glSpecializeShaderARB"));
    if (!pglSpecializeShader) die("no glSpecializeShader: GL_ARB_gl_spirv is missing");
  }

  // The reference scene (manifest reference).
  const json& R = m["reference"];
  int W = R["image"]["width"], H = R["image"]["height"], samples = R["image"]["samples"];
  Scene sc{numbers(R["model"]), numbers(R["camera"]["view_proj"]), numbers(R["normal_matrix"]),
           numbers(R["camera"]["eye"]), numbers(R["light"]["direction"]), R["world_per_uv"].get<float>()};
  Mesh mesh = plane(R["mesh"]["cells"].get<int>(), R["mesh"]["size"].get<float>());

  // Programs.
  GLuint prog;
  if (spirv) {
    prog = link(load_spirv(GL_VERTEX_SHADER, root, T["vertex"], T["specialization_constants"]),
                load_spirv(GL_FRAGMENT_SHADER, root, T["fragment"], T["specialization_constants"]), "spirv");
  } else {
    prog = link(compile(GL_VERTEX_SHADER, read_text(root / T["vertex"].get<std::string>()), T["vertex"]),
                compile(GL_FRAGMENT_SHADER, read_text(root / T["fragment"].get<std::string>()), T["fragment"]), target);
  }
  glUseProgram(prog);
  // Each scene uniform's value from where its `reference` key says the reference scene holds it.
  std::map<std::string, std::vector<float>> values;
  for (const auto& u : m["scene_uniforms"]) values[u["name"]] = numbers(at_path(m["reference"], u["reference"].get<std::string>(), manifest_path));
  for (const auto& u : m["uniforms"]) values[u["name"]] = numbers(u["value"]);
  if (spirv) {
    for (const auto& b : T["blocks"]) make_block(b, values);
  } else {
    for (const auto& u : m["scene_uniforms"]) set_uniform(prog, u["name"], u["type"], values.at(u["name"]));
    for (const auto& u : m["uniforms"]) set_uniform(prog, u["name"], u["type"], values.at(u["name"]));
  }
  // Textures on the units the manifest names (GL: gl_unit; SPIR-V: the binding is the unit).
  std::map<std::string, GLuint> textures;
  for (const auto& s : m["samplers"]) {
    int unit = spirv ? s["binding"]["spirv_binding"].get<int>() : s["binding"]["gl_unit"].get<int>();
    glActiveTexture(GL_TEXTURE0 + unit);
    GLuint t = upload_texture(root, s, es);
    textures[s["name"]] = t;
    if (!spirv) glUniform1i(glGetUniformLocation(prog, s["name"].get<std::string>().c_str()), unit);
  }

  // Draw into a multisampled float target, resolve, read back.
  GLuint fbo_ms, rb_color, rb_depth, fbo, rb_resolve;
  glGenFramebuffers(1, &fbo_ms);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_ms);
  glGenRenderbuffers(1, &rb_color);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_color);
  GLenum color_format = GL_RGBA32F;
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, color_format, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_color);
  glGenRenderbuffers(1, &rb_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) die("the multisampled float target is incomplete");
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glGenRenderbuffers(1, &rb_resolve);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_resolve);
  glRenderbufferStorage(GL_RENDERBUFFER, color_format, W, H);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_resolve);

  glBindFramebuffer(GL_FRAMEBUFFER, fbo_ms);
  glViewport(0, 0, W, H);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glClearColor(0, 0, 0, 0);
  glClearDepthf(1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  GLuint vao = upload_mesh(mesh, m["attributes"]);
  glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT, nullptr);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_ms);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
  glBlitFramebuffer(0, 0, W, H, 0, 0, W, H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  std::vector<float> rgba(size_t(W) * H * 4);
  glReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, rgba.data());
  if (GLenum e = glGetError(); e != GL_NO_ERROR) die("GL error " + std::to_string(e) + " while drawing");

  // Composite over the background (reference.image.composite) and quantise as an 8-bit PNG.
  std::vector<float> bg = numbers(R["image"]["background"]);
  std::vector<unsigned char> rgb(size_t(W) * H * 3);
  std::vector<float> alpha(size_t(W) * H);
  for (size_t i = 0; i < size_t(W) * H; ++i) {
    float a = std::clamp(rgba[i * 4 + 3], 0.0f, 1.0f);
    alpha[i] = a;
    for (int c = 0; c < 3; ++c)
      rgb[i * 3 + c] = static_cast<unsigned char>(std::lround(std::clamp(rgba[i * 4 + c] + (1.0f - a) * bg[c], 0.0f, 1.0f) * 255.0f));
  }
  if (!write_png(out, W, H, rgb)) die(out.string() + ": cannot write");
  int status = 0;

  if (!compare.empty()) {
    Image ref = load(compare);  // flipped into GL order, as the render
    if (ref.w != W || ref.h != H || ref.c < 3) die(compare.string() + ": not a " + std::to_string(W) + "x" + std::to_string(H) + " RGB image");
    // Edge pixels (partial coverage, or next to a change of coverage) are left out: MSAA resolves may differ there.
    double sum = 0, worst = 0;
    long counted = 0, edge = 0, over = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        size_t i = size_t(y) * W + x;
        bool inside = alpha[i] > 0.5f, is_edge = alpha[i] > 0.0f && alpha[i] < 1.0f;
        for (int dy = -1; dy <= 1 && !is_edge; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            int xx = std::clamp(x + dx, 0, W - 1), yy = std::clamp(y + dy, 0, H - 1);
            if ((alpha[size_t(yy) * W + xx] > 0.5f) != inside) is_edge = true;
          }
        if (is_edge) {
          ++edge;
          continue;
        }
        double d = 0;
        for (int c = 0; c < 3; ++c) d += std::fabs(rgb[i * 3 + c] / 255.0 - ref.px[i * ref.c + c]);
        d /= 3;
        sum += d;
        worst = std::max(worst, d);
        over += d > 8.0 / 255.0;
        ++counted;
      }
    double mean = sum / std::max(1L, counted);
    bool ok = mean <= 0.01 / 255.0;  // issue 29: what relief render samples is what the manifest states
    std::printf("%s: mean |difference| %.4f/255 over %ld pixels (%ld edge pixels left out), max %.1f/255, %ld over 8/255: %s\n",
                target.c_str(), mean * 255.0, counted, edge, worst * 255.0, over, ok ? "matches" : "DIFFERS");
    if (!ok) status = 1;
  }

  if (caster) {
    if (!T.contains("shadow_fragment")) die(manifest_path.string() + ": no shadow caster in the " + target + " target");
    // A directional light over the plane, an orthographic shadow map around it; the caster writes the depth of
    // the displaced surface. Each texel's depth, unprojected, must lie on the height field.
    const json& D = m["displacement"];
    const json& hf = D["height_field"];
    GLuint cprog;
    if (spirv)
      cprog = link(load_spirv(GL_VERTEX_SHADER, root, T["shadow_vertex"], T["specialization_constants"]),
                   load_spirv(GL_FRAGMENT_SHADER, root, T["shadow_fragment"], T["specialization_constants"]), "caster");
    else
    {
      std::string frag = read_text(root / T["shadow_fragment"].get<std::string>());
      if (flat_caster) {  // the polygon's depth, as a caster without displacement writes it: the check must reject it
        size_t at = frag.find("r.offset * world_per_uv");
        if (at == std::string::npos) die("--flat-caster: the caster's offset expression is not where expected");
        frag.replace(at, std::strlen("r.offset * world_per_uv"), "0.0");
      }
      cprog = link(compile(GL_VERTEX_SHADER, read_text(root / T["shadow_vertex"].get<std::string>()), T["shadow_vertex"]),
                   compile(GL_FRAGMENT_SHADER, frag, T["shadow_fragment"]), "caster");
    }
    glUseProgram(cprog);
    // The shadow reference scene the manifest states (displacement.shadow_caster.reference): the light's view-projection,
    // the map's size and depth format; the caster's uniforms from where each one's `reference` key points.
    const json& C = D["shadow_caster"];
    const json& CR = C["reference"];
    std::vector<float> vp = numbers(CR["view_proj"]);
    const int S = CR["map_size"].get<int>();
    if (CR["depth_format"] != "DEPTH_COMPONENT32F" && CR["depth_format"] != "DEPTH_COMPONENT24")
      die(manifest_path.string() + ": displacement.shadow_caster.reference.depth_format: unknown " + CR["depth_format"].dump());
    GLenum depth_format = CR["depth_format"] == "DEPTH_COMPONENT32F" ? GL_DEPTH_COMPONENT32F : GL_DEPTH_COMPONENT24;
    std::map<std::string, std::vector<float>> cvalues = values;
    for (const auto& u : C["uniforms"])  // each value where its `reference` (a path from the manifest's root) says
      cvalues[u["name"]] = numbers(at_path(m, u["reference"].get<std::string>(), manifest_path));
    if (spirv) {
      for (const auto& b : T["shadow_blocks"]) make_block(b, cvalues);
    } else {
      for (const auto& u : C["uniforms"]) set_uniform(cprog, u["name"], u["type"], cvalues.at(u["name"]));
      for (const auto& u : m["uniforms"]) set_uniform(cprog, u["name"], u["type"], values.at(u["name"]));
    }
    for (const auto& ds : C["samplers"]) {  // the caster program's own units
      int unit = spirv ? ds["spirv_binding"].get<int>() : ds["gl_unit"].get<int>();
      glActiveTexture(GL_TEXTURE0 + unit);
      GLuint tex = textures.at(ds["name"]);
      bool is3d = false;
      for (const auto& s2 : m["samplers"])
        if (s2["name"] == ds["name"]) is3d = s2["type"] == "sampler3D";
      glBindTexture(is3d ? GL_TEXTURE_3D : GL_TEXTURE_2D, tex);
      if (!spirv) glUniform1i(glGetUniformLocation(cprog, ds["name"].get<std::string>().c_str()), unit);
    }
    GLuint sfbo, sdepth;
    glGenFramebuffers(1, &sfbo);
    glBindFramebuffer(GL_FRAMEBUFFER, sfbo);
    glActiveTexture(GL_TEXTURE0 + 31);  // a unit no sampler uses: binding the map elsewhere would replace a sampler's texture
    glGenTextures(1, &sdepth);
    glBindTexture(GL_TEXTURE_2D, sdepth);
    glTexImage2D(GL_TEXTURE_2D, 0, GLint(depth_format), S, S, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, sdepth, 0);
    GLenum none = GL_NONE;
    glDrawBuffers(1, &none);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) die("the shadow map target is incomplete");
    glViewport(0, 0, S, S);
    glClear(GL_DEPTH_BUFFER_BIT);
    glBindVertexArray(vao);
    glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT, nullptr);
    std::vector<float> depth(size_t(S) * S);
    if (es) {
      die("--caster reads the depth map back, which OpenGL ES 3.0 cannot: use glsl450 or spirv");
    }
    glReadPixels(0, 0, S, S, GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
    if (GLenum e = glGetError(); e != GL_NO_ERROR) die("GL error " + std::to_string(e) + " in the caster pass");
    // The height field on the CPU: bilinear over level 0 with the height node's mapping.
    std::string hs_name = hf["sampler"];
    json hs;
    for (const auto& s2 : m["samplers"])
      if (s2["name"] == hs_name) hs = s2;
    Image himg = load(root / hs["file"].get<std::string>());
    int ch = std::string("rgba").find(hf.value("channel", std::string("r")));
    if (himg.c == 1) ch = 0;
    bool inv = hf.value("invert", false);
    float hscale = hf.value("scale", 1.0f), hbias = hf.value("bias", 0.0f);
    std::vector<float> tiling = hf.contains("tiling") ? numbers(hf["tiling"]) : std::vector<float>{1, 1};
    std::vector<float> toff = hf.contains("offset") ? numbers(hf["offset"]) : std::vector<float>{0, 0};
    float depth_uv = hf["depth"].get<float>(), refp = hf.value("reference_plane", 1.0f);
    // The stage's uv is the mesh's through a texcoord node: its depth is in those units.
    std::vector<float> uvt = numbers(hf["uv_tiling"]), uvo = numbers(hf["uv_offset"]);
    depth_uv /= 0.5f * (std::fabs(uvt[0]) + std::fabs(uvt[1]));
    std::string wrap = hs["wrap"];
    auto texel = [&](int i, int j) {
      auto w = [&](int k, int nn) {
        if (wrap == "clamp") return std::clamp(k, 0, nn - 1);
        if (wrap == "mirror") {
          int mm = ((k % (2 * nn)) + 2 * nn) % (2 * nn);
          return mm < nn ? mm : 2 * nn - 1 - mm;
        }
        return ((k % nn) + nn) % nn;
      };
      float t = himg.px[(size_t(w(j, himg.h)) * himg.w + w(i, himg.w)) * himg.c + ch];
      float hv = (inv ? 1.0f - t : t) * hscale + hbias;
      return std::clamp(hv, 0.0f, 1.0f);
    };
    auto height_at = [&](float u, float v) {
      u = u * uvt[0] + uvo[0];
      v = v * uvt[1] + uvo[1];
      float px = (u * tiling[0] + toff[0]) * himg.w - 0.5f, py = (v * tiling[1] + toff[1]) * himg.h - 0.5f;
      int i = int(std::floor(px)), j = int(std::floor(py));
      float fx = px - i, fy = py - j;
      return (texel(i, j) * (1 - fx) + texel(i + 1, j) * fx) * (1 - fy) + (texel(i, j + 1) * (1 - fx) + texel(i + 1, j + 1) * fx) * fy;
    };
    std::vector<float> inv_vp = mat4_inverse(vp);
    float world_per_uv = sc.world_per_uv, amplitude = depth_uv * world_per_uv;
    long covered = 0, good = 0, below = 0;
    double worst = 0;
    for (int y = 2; y < S - 2; ++y)
      for (int x = 2; x < S - 2; ++x) {
        float d = depth[size_t(y) * S + x];
        if (d >= 1.0f) continue;  // no surface
        float ndc[4] = {(x + 0.5f) / S * 2 - 1, (y + 0.5f) / S * 2 - 1, d * 2 - 1, 1};
        float p[4] = {0, 0, 0, 0};
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) p[r] += inv_vp[c * 4 + r] * ndc[c];
        for (int r = 0; r < 3; ++r) p[r] /= p[3];
        float u = p[0] / 2.0f + 0.5f, v = p[1] / 2.0f + 0.5f;
        if (u < 0.01f || u > 0.99f || v < 0.01f || v > 0.99f) continue;  // the plane's border
        ++covered;
        if (std::getenv("RELIEF_HOST_DEBUG") && covered % 20000 == 1)
          std::printf("  texel (%d, %d) depth %.6f -> p (%.4f, %.4f, %.5f), height %.4f, expected z %.5f\n", x, y, d, p[0], p[1], p[2],
                      height_at(u, v), (height_at(u, v) - refp) * amplitude);
        float expected = (height_at(u, v) - refp) * amplitude;  // the surface's z there
        double err = std::fabs(p[2] - expected) / std::max(amplitude, 1e-6f);
        worst = std::max(worst, err);
        good += err < 0.03;
        below += p[2] < -(refp)*amplitude - 0.01f * amplitude;  // deeper than the floor: impossible
      }
    double frac = covered ? double(good) / covered : 0;
    // On the surface: most texels within 3% of the depth (the stage's own approximation decides how many; a flat
    // caster, writing the polygon's depth, has nearly none), none below the floor.
    bool ok = covered > S * S / 4 && frac > 0.8 && below == 0;
    std::printf("%s caster: %ld shadow-map texels on the plane, %.1f%% within 3%% of the depth of the height field there, "
                "%ld below its floor, worst %.2f of the depth: %s\n",
                target.c_str(), covered, 100 * frac, below, worst, ok ? "on the surface" : "OFF THE SURFACE");
    if (!ok) status = 1;
  }
  eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(dpy, ctx);
  eglTerminate(dpy);
  return status;
}
