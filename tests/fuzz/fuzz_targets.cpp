#include "fuzz_targets.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/codegen/codegen.hpp"
#include "core/codegen/glsl_check.hpp"
#include "core/model/material_io.hpp"
#include "core/model/validate.hpp"
#include "core/stages/loop_bounds.hpp"
#include "core/stages/stage_decl.hpp"
#include "io/image_io.hpp"

namespace fs = std::filesystem;

namespace relief::fuzz {

namespace {
[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz property failed: %s\n", what);
  std::abort();
}
}  // namespace

void material(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  LoadResult r = parse_material(text, "<fuzz>", "/nonexistent");
  if (!r.graph) {
    if (r.diagnostics.empty()) fail("a refused material must say why");
    return;
  }
  std::string once = serialize_material(*r.graph);
  LoadResult again = parse_material(once, "<fuzz>", "/nonexistent");
  if (!again.graph) fail("a serialized graph must parse again");
  if (serialize_material(*again.graph) != once) fail("serialization must be a fixed point");
}

void codegen(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  LoadResult r = parse_material(text, "<fuzz>", "/nonexistent");
  if (!r.graph) return;
  ValidateOptions vo;
  vo.check_textures = false;
  Diagnostics d = validate(*r.graph, "<fuzz>", vo);
  CodegenOptions co;
  co.check_textures = false;
  for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    CodegenResult g = generate(*r.graph, t, "<fuzz>", co);
    if (!g.shader) {
      if (!has_errors(g.diagnostics)) fail("failed generation must carry an error");
      continue;
    }
    if (has_errors(d)) fail("generation succeeded on a graph that validation rejects");
    for (const StageCode* c : {&g.shader->vertex, &g.shader->fragment}) {
      size_t lines = 0;
      for (char ch : c->text) lines += ch == '\n';
      if (lines != c->lines.size()) fail("every generated line must have an origin");
    }
    if (t == Target::GLSL450 && !check_shader(*g.shader).ok) fail("a generated shader must pass glslang");
  }
}

void image(const uint8_t* data, size_t size) {
  static const char* kExt[] = {".png", ".exr", ".tif", ".jpg", ".hdr", ".tga", ".bmp", ".dds"};
  static const fs::path dir = fs::temp_directory_path() / ("relief-fuzz-image-" + std::to_string(::getpid()));
  static bool made = fs::create_directories(dir) || true;
  (void)made;
  const char* ext = kExt[size ? data[0] % 8 : 0];
  fs::path p = dir / (std::string("input") + ext);
  {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  ImageLimits limits;
  limits.max_pixels = 512LL * 512LL;  // small: decoding time, not size, bounds how much is explored
  limits.max_side = 4096;
  std::string err;
  auto img = load_image(p, &err, limits);
  if (!img) {
    if (err.empty() || err.find(p.string()) == std::string::npos) fail("a refused image must be named in the message");
    return;
  }
  if (img->width <= 0 || img->height <= 0 || img->channels < 1 || img->channels > 4) fail("loaded image has a bad shape");
  if (img->pixels.size() != size_t(img->width) * img->height * img->channels) fail("pixel count does not match");
}

void stage_file(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  (void)read_header(text);
  (void)declaration_of(text);
  stage_loops::Names names;
  stage_loops::collect_constants(text, &names.constants);
  names.constants["RELIEF_TEST_CAP"] = 64;
  names.params["RELIEF_TEST_STEPS"] = {1, 256};
  auto a = stage_loops::check(text, names);
  auto b = stage_loops::check(text, names);
  long lines = 1 + long(std::count(text.begin(), text.end(), '\n'));
  if (a.size() != b.size()) std::abort();
  for (const auto& p : a)
    if (p.line < 1 || p.line > lines || p.message.empty()) std::abort();
  if (a.empty() && !stage_loops::check("float relief_fuzz_pad = 1.0;\n" + text, names).empty()) std::abort();
}

}  // namespace relief::fuzz
