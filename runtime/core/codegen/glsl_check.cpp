#include "core/codegen/glsl_check.hpp"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <memory>
#include <mutex>
#include <regex>
#include <sstream>

namespace relief {

namespace {

void init_once() {
  static std::once_flag flag;
  std::call_once(flag, [] { glslang::InitializeProcess(); });
}

void attach_origin(ShaderDiagnostic& d, const StageCode& code) {
  if (const LineOrigin* o = code.origin(d.line)) {
    d.node = o->node;
    d.file = o->file;
    d.file_line = o->file_line;
  }
}

}  // namespace

std::vector<ShaderDiagnostic> parse_glslang_log(const std::string& log, const std::string& stage) {
  std::vector<ShaderDiagnostic> out;
  static const std::regex kLine(R"(^(ERROR|WARNING): ([^:]*):(\d+): (.*)$)");
  static const std::regex kPlain(R"(^(ERROR|WARNING): (.*)$)");
  std::istringstream in(log);
  std::string l;
  std::smatch m;
  while (std::getline(in, l)) {
    ShaderDiagnostic d;
    d.stage = stage;
    if (std::regex_match(l, m, kLine)) {
      d.severity = m[1] == "ERROR" ? "error" : "warning";
      d.line = std::stoi(m[3]);
      d.message = m[4];
    } else if (std::regex_match(l, m, kPlain)) {
      d.severity = m[1] == "ERROR" ? "error" : "warning";
      d.message = m[2];
      // glslang's summary line repeats the count of errors; it adds nothing.
      if (d.message.find("compilation errors.  No code generated.") != std::string::npos) continue;
    } else {
      continue;
    }
    out.push_back(std::move(d));
  }
  return out;
}

ShaderCheck check_shader(const GeneratedShader& s) {
  init_once();
  ShaderCheck result;
  const bool vulkan = s.target == Target::Vulkan;
  EShMessages msgs = static_cast<EShMessages>(EShMsgDefault | EShMsgCascadingErrors |
                                              (vulkan ? (EShMsgSpvRules | EShMsgVulkanRules) : 0));
  struct StageIn { EShLanguage lang; const char* name; const StageCode* code; };
  StageIn stages[] = {{EShLangVertex, "vertex", &s.vertex}, {EShLangFragment, "fragment", &s.fragment}};
  std::vector<std::unique_ptr<glslang::TShader>> shaders;
  glslang::TProgram program;
  bool parsed = true;
  for (const auto& st : stages) {
    auto sh = std::make_unique<glslang::TShader>(st.lang);
    const char* text = st.code->text.c_str();
    int len = static_cast<int>(st.code->text.size());
    const char* name = st.name;
    sh->setStringsWithLengthsAndNames(&text, &len, &name, 1);
    if (vulkan) {
      sh->setEnvInput(glslang::EShSourceGlsl, st.lang, glslang::EShClientVulkan, 100);
      sh->setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_0);
      sh->setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_0);
    }
    bool ok = sh->parse(GetDefaultResources(), 100, false, msgs);
    for (auto& d : parse_glslang_log(sh->getInfoLog(), st.name)) {
      attach_origin(d, *st.code);
      result.diagnostics.push_back(std::move(d));
    }
    parsed &= ok;
    program.addShader(sh.get());
    shaders.push_back(std::move(sh));
  }
  if (!parsed) return result;
  if (!program.link(msgs)) {
    for (auto& d : parse_glslang_log(program.getInfoLog(), "link")) result.diagnostics.push_back(std::move(d));
    return result;
  }
  if (vulkan) {
    glslang::SpvOptions opt;
    opt.validate = true;
    glslang::GlslangToSpv(*program.getIntermediate(EShLangVertex), result.spirv_vertex, &opt);
    glslang::GlslangToSpv(*program.getIntermediate(EShLangFragment), result.spirv_fragment, &opt);
    if (result.spirv_vertex.empty() || result.spirv_fragment.empty()) {
      result.diagnostics.push_back({"error", "link", 0, "SPIR-V generation produced no code", -1, {}, 0});
      return result;
    }
  }
  result.ok = true;
  for (const auto& d : result.diagnostics) result.ok &= d.severity != "error";
  return result;
}

bool check_hlsl(const std::string& text, bool fragment, std::vector<ShaderDiagnostic>* diagnostics) {
  init_once();
  EShLanguage lang = fragment ? EShLangFragment : EShLangVertex;
  const char* stage = fragment ? "fragment" : "vertex";
  EShMessages msgs = static_cast<EShMessages>(EShMsgDefault | EShMsgCascadingErrors | EShMsgReadHlsl |
                                              EShMsgSpvRules | EShMsgVulkanRules);
  glslang::TShader sh(lang);
  const char* t = text.c_str();
  int len = static_cast<int>(text.size());
  const char* name = stage;
  sh.setStringsWithLengthsAndNames(&t, &len, &name, 1);
  sh.setEntryPoint("main");
  sh.setEnvInput(glslang::EShSourceHlsl, lang, glslang::EShClientVulkan, 100);
  sh.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_0);
  sh.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_0);
  bool ok = sh.parse(GetDefaultResources(), 100, false, msgs);
  auto add = [&](const std::string& log, const char* st) {
    for (auto& d : parse_glslang_log(log, st)) {
      ok &= d.severity != "error";
      if (diagnostics) diagnostics->push_back(std::move(d));
    }
  };
  add(sh.getInfoLog(), stage);
  if (!ok) return false;
  glslang::TProgram program;
  program.addShader(&sh);
  if (!program.link(msgs)) {
    add(program.getInfoLog(), "link");
    return false;
  }
  std::vector<uint32_t> spirv;
  glslang::SpvOptions opt;
  opt.validate = true;
  glslang::GlslangToSpv(*program.getIntermediate(lang), spirv, &opt);
  if (spirv.empty()) {
    if (diagnostics) diagnostics->push_back({"error", stage, 0, "SPIR-V generation produced no code", -1, {}, 0});
    return false;
  }
  return ok;
}

std::string format_with_context(const ShaderDiagnostic& d, const GeneratedShader& s, int context) {
  std::ostringstream o;
  o << d.stage;
  if (d.line > 0) o << ":" << d.line;
  o << ": " << d.severity << ": ";
  if (d.node >= 0) o << "node " << d.node;
  if (!d.file.empty()) o << (d.node >= 0 ? " " : "") << "(" << d.file << ":" << d.file_line << ")";
  if (d.node >= 0 || !d.file.empty()) o << ": ";
  o << d.message << "\n";
  const StageCode* code = d.stage == "vertex" ? &s.vertex : d.stage == "fragment" ? &s.fragment : nullptr;
  if (!code || d.line <= 0) return o.str();
  std::vector<std::string> lines;
  std::istringstream in(code->text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  int lo = std::max(1, d.line - context), hi = std::min(static_cast<int>(lines.size()), d.line + context);
  for (int i = lo; i <= hi; ++i) {
    char num[16];
    std::snprintf(num, sizeof num, "%5d", i);
    o << (i == d.line ? " >" : "  ") << num << " | " << lines[i - 1] << "\n";
  }
  return o.str();
}

}  // namespace relief
