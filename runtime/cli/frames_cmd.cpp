// relief convert-normals: a normal map from tangent space to object space or back, over a shipped mesh's uv layout
// (docs/FRAMES.md).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "cli/cli.hpp"
#include "core/geometry/frames.hpp"
#include "core/geometry/mesh.hpp"
#include "io/image_io.hpp"

namespace relief::cli {

namespace fs = std::filesystem;

namespace {
const char* kHelp = R"(Usage: relief convert-normals IN.png --to object|tangent --mesh plane|sphere|cube|torus -o OUT.png [--bits 8|16]

Converts a normal map (RGB = n * 0.5 + 0.5; tangent space with OpenGL green) between tangent space and object
space over the uv layout of one of Relief's meshes, with the frame the generated fragment shader builds: an
object-space map made this way renders like the original with the object-space normal map stage (docs/FRAMES.md).
Texels several places of the mesh share (repeated or mirrored uvs: the cube's faces, the torus's three repeats)
cannot hold one object-space normal for all of them: the command counts them and warns. Default --bits 16.
)";
}  // namespace

int cmd_convert_normals(const Args& a, const std::vector<std::string>&) {
  std::string err;
  auto out = a.get("-o") ? a.get("-o") : a.get("--output");
  auto to = a.get("--to");
  auto mesh_name = a.get("--mesh");
  if (a.positional.size() != 1 || !out || !to || !mesh_name) {
    std::fputs(kHelp, stderr);
    return kUsage;
  }
  if (*to != "object" && *to != "tangent") {
    std::fprintf(stderr, "relief convert-normals: --to %s: expected object or tangent\n", to->c_str());
    return kUsage;
  }
  auto kind = mesh_kind_from_string(*mesh_name);
  if (!kind) {
    std::fprintf(stderr, "relief convert-normals: --mesh %s: expected plane, sphere, cube or torus\n", mesh_name->c_str());
    return kUsage;
  }
  double bits = 16;
  if (!read_numbers(a, "convert-normals", {{"--bits", &bits, 8, 16, true}})) return kUsage;
  if (bits != 8 && bits != 16) {
    std::fprintf(stderr, "relief convert-normals: --bits %g: expected 8 or 16\n", bits);
    return kUsage;
  }
  // The output keeps what --bits says: PNG or TIFF at 8 or 16 bits, or EXR in float. A lossy or 8-bit-only format
  // (JPEG, ...) would quietly lose what the conversion computed, so it is refused before any work.
  std::string ext = fs::path(*out).extension().string();
  for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  bool exr = ext == ".exr", tiff = ext == ".tif" || ext == ".tiff";
  if (!exr && !tiff && ext != ".png") {
    std::fprintf(stderr, "relief convert-normals: %s: writes .png or .tif (8 or 16 bits, --bits) or .exr (float); %s would "
                 "not keep the %d-bit normals\n", out->c_str(), ext.empty() ? "a file without an extension" : ext.c_str(), int(bits));
    return kUsage;
  }
  auto in = load_image(a.positional[0], &err);
  if (!in) {
    std::fprintf(stderr, "relief convert-normals: %s\n", err.c_str());
    return kIoError;
  }
  if (in->channels < 3) {
    std::fprintf(stderr, "relief convert-normals: %s: a normal map needs three channels (it has %d)\n", a.positional[0].c_str(),
                 in->channels);
    return kUsage;
  }
  Mesh mesh = make_mesh(*kind);
  Image result;
  NormalConversion s = convert_normal_map(*in, mesh, *to == "object" ? NormalSpace::Object : NormalSpace::Tangent, &result);
  std::vector<std::string> names = {"R", "G", "B", "A"};
  names.resize(std::clamp(result.channels, 1, 4));
  bool saved = exr ? save_exr(*out, result, names, &err) : tiff ? save_tiff(*out, result, &err, int(bits))
                                                                              : save_png(*out, result, &err, int(bits));
  if (exr) bits = 32;  // float
  if (!saved) {
    std::fprintf(stderr, "relief convert-normals: %s\n", err.c_str());
    return kIoError;
  }
  std::printf("%s -> %s (%s space over the %s's uvs, %dx%d, %d-bit%s): %ld of %ld texels covered, %ld filled beside seams\n",
              a.positional[0].c_str(), out->c_str(), to->c_str(), mesh_name->c_str(), result.width, result.height, int(bits),
              exr ? " float" : "",
              s.covered, s.texels, s.filled);
  if (s.conflicted)
    std::fprintf(stderr,
                 "relief convert-normals: warning: %ld texels (%.0f%% of those covered) serve several places of the %s whose "
                 "frames disagree (repeated or mirrored uvs); one %s-space texel cannot be right for all of them\n",
                 s.conflicted, 100.0 * double(s.conflicted) / double(std::max(1L, s.covered)), mesh_name->c_str(), to->c_str());
  return kOk;
}

Command convert_normals_command() {
  return {"convert-normals",
          "  convert-normals IN --to object|tangent --mesh KIND -o OUT\n"
          "                                 a normal map from one reference frame to the other over a mesh's uvs\n",
          kHelp, {"--to", "--mesh", "-o", "--output", "--bits"}, {}, cmd_convert_normals};
}

}  // namespace relief::cli
