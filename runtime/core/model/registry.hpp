// The node-type registry: every node type declares its ports, parameters, requirements and the GLSL it emits.
// Parallax stages declare themselves in their own GLSL file (a header of `// @` lines, docs/STAGES.md), read by
// stage_decl.cpp from shaders/stages/ and from user stage folders; the other built-in node types are in
// nodes.cpp. A node type never walks the graph; codegen hands it expressions for its inputs.
#pragma once
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <optional>
#include <string_view>

#include "core/util/diagnostics.hpp"
#include "core/model/graph.hpp"
#include "core/model/types.hpp"

namespace relief {

// Things a stage needs from the geometry or the scene. Codegen declares attributes, varyings and
// uniforms only for the union of what the reachable nodes ask for.
enum Requirement : unsigned {
  kNeedUV = 1u << 0,          // a_uv / v_uv
  kNeedNormal = 1u << 1,      // a_normal / v_normal_ws, geometric normal
  kNeedTangent = 1u << 2,     // a_tangent (xyz + handedness w) / tangent frame
  kNeedPosition = 1u << 3,    // world-space position varying
  kNeedViewWS = 1u << 4,      // world-space view vector (needs camera position)
  kNeedViewTS = 1u << 5,      // tangent-space view vector (needs the tangent frame)
  kNeedLight = 1u << 6,       // scene light direction (world space)
  kNeedUVDerivs = 1u << 7,    // dFdx/dFdy of the base uv, taken outside any loop
  kNeedLightTS = 1u << 8,     // the light direction in tangent space (self-shadowing)
  kNeedDisplacement = 1u << 9,  // the vertex shader moves vertices by the height field (a dense mesh)
};

// Builtin expressions an unconnected input can default to.
struct Builtin {
  const char* name;   // as written in PortDesc::fallback, e.g. "@uv"
  const char* expr;   // GLSL expression in main()
  unsigned needs;
};
const std::vector<Builtin>& builtins();

struct PortDesc {
  std::string name;
  PortType type;
  bool required = false;
  // For an unconnected optional input: a builtin ("@uv", "@normal") or a GLSL literal ("1.0").
  // Empty: the emitter checks `connected` itself (an optional sampler, say).
  std::string fallback;
  std::string doc;
};

struct ParamDesc {
  std::string name;
  ParamKind kind = ParamKind::Float;
  Value def;
  double min = 0.0, max = 1.0;   // numeric kinds: inclusive range, checked by validation
  // The range a slider spans (what users set; values outside stay valid, typed in exactly); NaN: [min, max].
  double soft_min = std::numeric_limits<double>::quiet_NaN(), soft_max = std::numeric_limits<double>::quiet_NaN();
  // When set, validation warns about a value above soft_max with this text (what goes wrong there).
  std::string above_soft;
  bool live = true;              // true: a uniform, changes need no recompile; false: structural
  // A live number whose one value literal_at is compiled in as a literal instead (`@param ... literal_at=V`): the code
  // that value switches off is then dropped from the shader; a change to or from it regenerates.
  std::optional<double> literal_at;
  // Whether value v of this parameter is a uniform (else a literal in the generated code).
  bool uniform_for(const Value& v) const { return live && !(literal_at && v.num[0] == *literal_at); }
  std::vector<std::string> choices;  // Enum kind
  std::string doc;
};

struct NodeType;

// The shader stage an emitter writes to.
enum class ShaderStage { Vertex, Fragment };

// What a node's emitter sees: expressions for its inputs, names for its outputs and parameters,
// and places to put helper code, each naming the shader stage it goes to. Implemented by codegen.
class EmitContext {
 public:
  virtual ~EmitContext() = default;
  virtual int node_id() const = 0;
  // Expression for input port `port`, converted to the port's type; its fallback when unconnected.
  virtual std::string in(const std::string& port) = 0;
  virtual bool connected(const std::string& port) const = 0;
  // Name of the variable (value ports) or function/sampler (heightfield, sampler ports) for an output.
  virtual std::string out(const std::string& port) = 0;
  // Whether an output port is linked to a node that generates code (emit only what is used).
  virtual bool used(const std::string& port) const = 0;
  // A parameter's expression: the uniform's name for live parameters (a literal at a value compiled in,
  // ParamDesc::literal_at), a literal for structural ones.
  virtual std::string param(const std::string& name) = 0;
  // A parameter's value, for structural decisions (which code to emit).
  virtual const Value& value(const std::string& name) const = 0;
  // The node's per-pixel branches (Node::branches; empty for every node type but the dispatch).
  virtual const std::vector<Branch>& branches() const = 0;
  // Declares a sampler uniform bound to this node's texture parameter; returns its name.
  virtual std::string sampler(PortType type, const std::string& texture_param) = 0;
  // Declares a sampler for a structure baked from the height map behind input `field_port` (a heightfield
  // linked from a height node): "maxpyramid", or "distance3d" with `slices` height slices. Only stages that
  // call this make the renderer bake anything.
  struct BakeRef {
    std::string sampler;      // the baked texture's sampler
    std::string wrap;         // the height texture's wrap mode
    std::string tiling, offset;  // expressions of the height node's tiling and offset
    bool packed = false;         // a distance3d bake read in its 8-bit form (BakeInfo::packed)
  };
  // `packable`: the stage reads a distance3d volume's 8-bit form too (BakeInfo::packed); the generator decides.
  virtual BakeRef bake(const std::string& kind, const std::string& field_port, int slices = 0, bool packable = false) = 0;
  // The height field behind input `field_port`, resolved once by the generator: the height node, the texture
  // feeding it and the names its code goes by. Null (and an error on the port) when the input is not linked from
  // a height node fed by a texture node. Stages never walk the graph for it.
  struct HeightSource {
    int height_node = -1, texture_node = -1;
    std::string function;        // h(uv, dx, dy): the height node's field
    std::string sampler;         // the texture's sampler
    std::string wrap;            // repeat | clamp | mirror
    std::string tiling, offset;  // the height node's tiling and offset uniforms
    std::string scale, bias;     // the height node's scale and bias uniforms
    int channel = 0;             // the texture channel holding the height (r, g, b, a: 0..3)
    bool invert = false;         // the height node's invert
    std::string file;            // the texture parameter as written in the material
  };
  virtual const HeightSource* height_source(const std::string& field_port) = 0;
  // The depth expression of the reachable stage that displaces the height field behind `field_port` (a
  // parallax stage or vertex displacement on the same height node); "" when there is none.
  virtual std::string displacement_depth(const std::string& field_port) = 0;
  // The vertex shader, for stages that move geometry (vertex displacement):
  //  - vertex_uv: the expression of input `uv_port` per vertex (unconnected: the mesh uv; a texcoord node: its
  //    tiling and offset applied) and the world size of one such uv unit; nothing (and an error) otherwise.
  //  - vertex_field: makes the height function behind `field_port` callable there (its sampler, uniforms, files).
  //  - line(ShaderStage::Vertex, ...): code in the vertex shader's main after `pos_ws` (world position, vec4).
  //  - dense_mesh: the renderer draws the mesh with `resolution` cells along each side; one stage per material.
  struct VertexUV {
    std::string uv, world_per_uv;
  };
  virtual std::optional<VertexUV> vertex_uv(const std::string& uv_port) = 0;
  virtual bool vertex_field(const std::string& field_port) = 0;
  // Declares the sampler feeding `port` (a texture node's) in the vertex shader too, with math.glsl; false with a
  // diagnostic when the port has none. Its name is in(port).
  virtual bool vertex_sampler(const std::string& port) = 0;
  virtual bool dense_mesh(int resolution) = 0;
  // Whether a file from shaders/ (or a user stage's file) names `name` in its code, outside its header.
  virtual bool file_mentions(const std::string& file, const std::string& name) = 0;
  // Includes a file from shaders/ once per shader (shared helpers) into `stage`.
  virtual void include_once(ShaderStage stage, const std::string& file) = 0;
  // Includes a file from shaders/ for this node into `stage`, with macro renames (name -> replacement) around it,
  // so one stage file serves every instance ("relief_pom" -> "relief_pom_n3").
  virtual void include_instance(ShaderStage stage, const std::string& file, const std::map<std::string, std::string>& renames) = 0;
  // A per-node name for a helper: "<base>_n<id>".
  virtual std::string local(const std::string& base) const = 0;
  // Code in the stage's main(), in walk order.
  virtual void line(ShaderStage stage, const std::string& code) = 0;
  // The same, its origin a line of a stage file (a @call): glslang's errors on it name that file and line.
  virtual void line_from(ShaderStage stage, const std::string& code, const std::string& file, int file_line) {
    (void)file, (void)file_line;
    line(stage, code);
  }
  // Code at the stage's global scope, after its includes (per-node helper functions).
  virtual void global(ShaderStage stage, const std::string& code) = 0;
  // Writes the fragment colour (output node only).
  virtual void frag_output(const std::string& expr) = 0;
  // Writes gl_FragDepth (a stage's depth-offset option).
  virtual void frag_depth(const std::string& expr) = 0;
  virtual void require(unsigned needs) = 0;
};

// What a node type is for. Code asks the family (or the helpers below), never compares ids or names.
enum class Family { Source, Height, Parallax, Displacement, Normal, Shading, Output };
std::string_view to_string(Family f);
std::optional<Family> family_from_string(std::string_view s);

// A parameter setting the benchmark sweeps for a stage, declared by its `@bench` lines.
struct BenchSetting {
  std::map<std::string, Value> params;
  bool quick = true;  // part of `relief bench --quick`
  bool full = true;   // part of the full `relief bench`
  bool sweep = false; // part of the map-size sweep (`relief bench --sizes`): the exact stages and their baselines
};

struct StageDecl;  // stage_decl.hpp: what a stage file declared

struct NodeType {
  std::string id;        // stable id used in materials, the CLI, docs and benchmarks
  Family family = Family::Source;
  std::string title;
  std::string doc;
  std::vector<PortDesc> inputs;
  std::vector<PortDesc> outputs;
  std::vector<ParamDesc> params;
  unsigned needs = 0;
  std::string cost;          // fetches per pixel as a function of its parameters
  std::string failure_mode;  // known failure mode and the guard against it
  std::function<void(EmitContext&)> emit;

  // Declared in a stage file: the file (absolute), whether it came from a user stage folder, and the rest
  // of its declaration. Empty for the node types written in C++.
  std::filesystem::path source;
  std::string source_hash;  // the file's content_hash (core/util/hash.hpp): what a material records for a user stage
  bool user = false;
  std::shared_ptr<const StageDecl> decl;
  std::string bake;                   // the structure it traces ("maxpyramid", ...), empty for none
  std::vector<BenchSetting> bench;    // settings the benchmark sweeps
  std::vector<BenchSetting> fit;      // settings `relief fit` tries (empty: the bench settings)
  bool has_branches = false;          // its nodes hold Node::branches (the per-pixel dispatch)

  // A stage that displaces the surface (a parallax stage or vertex displacement): what `--method` swaps.
  bool displaces() const { return family == Family::Parallax || family == Family::Displacement; }
  // A stage that runs one method: what `--method`, a method swap and a dispatch branch can name (not a dispatch).
  bool single_stage() const { return displaces() && !has_branches; }
  const PortDesc* input(const std::string& name) const;
  const PortDesc* output(const std::string& name) const;
  const ParamDesc* param(const std::string& name) const;
  // One of its stage file's own parameters (steps, iterations, slices), not depth, reference plane or the
  // options every parallax stage has; null for those and for the node types written in C++.
  const ParamDesc* own_param(const std::string& name) const;
};

class Registry {
 public:
  // The current registry: the C++ node types, the stage files of shaders/stages/ and those of the user stage
  // folders. Built on first use; reload() replaces it (earlier registries stay alive, so pointers into them
  // held across a reload remain valid).
  static const Registry& instance();
  // Rebuilds the registry with these user stage folders (replacing the earlier set). Returns the problems
  // found in stage files, each naming file and line; a stage file with an error is left out, the rest load.
  static Diagnostics reload(const std::vector<std::filesystem::path>& user_dirs);
  static Diagnostics reload();  // with the same folders (a stage file changed)
  // The user stage folders RELIEF_STAGES names (':'-separated), as relief and relief-gpu-bench read them.
  static std::vector<std::filesystem::path> stage_dirs_from_environment();
  static const std::vector<std::filesystem::path>& user_dirs();
  // Adds the `stages/` folder beside a material to the user folders (a reload when it is new). Returns the
  // problems of that folder's stage files.
  static Diagnostics use_stages_beside(const std::filesystem::path& material);
  // Problems found by the last build (also the first, lazy one).
  static const Diagnostics& load_diagnostics();

  const NodeType* find(const std::string& id) const;
  const std::vector<std::unique_ptr<NodeType>>& types() const { return types_; }
  // Every stage of a family, in registry order.
  std::vector<const NodeType*> of_family(Family f) const;
  // The normal stage a generated material uses (relief new, the bench's graphs): the first, in registry order
  // (built-in stage files by @order, then the user's) whose one required input is a height field, or, with
  // `from_map`, a tangent-space normal texture (a sampler input and the tangent frame), with that input. Null when
  // there is none.
  struct GeneratedNormal {
    const NodeType* type = nullptr;
    std::string input;  // the required input a generated material links
  };
  GeneratedNormal generated_normal_stage(bool from_map) const;
  void add(NodeType t);
  // Stage ids whose files did not load, with the first problem ("FILE:LINE: message").
  const std::map<std::string, std::string>& broken() const { return broken_; }

 private:
  friend std::shared_ptr<const Registry> build_registry(const std::vector<std::filesystem::path>&, Diagnostics*);
  std::vector<std::unique_ptr<NodeType>> types_;
  std::map<std::string, std::string> broken_;
};

void register_builtin_nodes(Registry& r);  // nodes.cpp
// The stage folder next to a material (`stages/` beside it), when there is one.
std::optional<std::filesystem::path> stages_beside(const std::filesystem::path& material);

}  // namespace relief
