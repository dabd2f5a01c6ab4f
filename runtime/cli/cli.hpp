// The `relief` command line: argument parsing and subcommands over the runtime libraries.
#pragma once
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/util/diagnostics.hpp"
#include "core/model/graph.hpp"
#include "core/geometry/scene.hpp"

namespace relief::cli {

// Documented exit codes (relief --help, docs/CLI.md).
enum Exit : int {
  kOk = 0,
  kInvalidMaterial = 1,  // the material file is malformed or fails validation
  kUsage = 2,            // bad command-line arguments
  kIoError = 3,          // a file could not be read or written (textures, outputs)
  kNoGpuContext = 4,     // no headless OpenGL context could be created
  kShaderError = 5,      // glslang or the driver rejected a generated shader
  kUnreachable = 6,      // relief fit: no setting meets the budget at some angle
  kCheckFailed = 7,      // relief bench --exact-check: an exact stage missed a first surface
};

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> options;  // "--size" -> values (repeatable)
  std::vector<std::string> flags;
  std::vector<std::string> valued;  // the options that take a value (for "did you mean")
  bool has(const std::string& f) const;
  std::optional<std::string> get(const std::string& o) const;
};

// Parses argv against the options that take a value; anything else starting with '-' is a flag.
// Returns false and sets *error for a missing value.
bool parse_args(const std::vector<std::string>& argv, const std::vector<std::string>& valued, Args* out, std::string* error);

// False, after printing "relief CMD: unknown option ... (did you mean ...)", when a flag is not in `allowed`.
bool known_flags(const Args& a, const std::vector<std::string>& allowed, const char* cmd);

// A word as a shell reads it back: as is when it holds only safe characters, else in single quotes ("try:" hints).
std::string shell_quote(const std::string& s);

// A whole, finite number ("1.5", "-3"); false for anything else.
bool parse_number(const std::string& s, double* v);

// Numeric options: each one given is read into *value and checked against [lo, hi] (and to be a whole number when
// `whole`); false after printing "relief COMMAND: NAME VALUE: expected ..." for the first bad one.
struct NumberOption {
  const char* name;
  double* value;
  double lo, hi;
  bool whole = false;
};
bool read_numbers(const Args& a, const char* command, std::initializer_list<NumberOption> options);
// --size WxH, when given, into *w and *h (each 1..max); false after printing "relief COMMAND: --size S: expected ...".
bool read_size(const Args& a, const char* command, int max, int* w, int* h);

// --camera NAME|all of a loaded scene (NAME empty: its first camera, or the framing camera when it has none; all:
// every camera) into *out; false after printing "relief COMMAND: FILE: no camera named ...".
bool pick_cameras(const relief::Scene& s, const std::string& name, const char* command, std::vector<relief::SceneCamera>* out);

// The one exit code for a material's diagnostics, for every command (docs/CLI.md): 1 for a malformed or
// invalid material, 3 when the only errors are files that cannot be read, 0 when there are no errors.
int exit_code_for(const relief::Diagnostics& ds);
// Loads MATERIAL (the embedded default when `path` is empty), prints its problems and, with `check`, validates
// it (textures included) and warns about quantised height maps. Returns the exit code (0: *g is set).
int load_graph(const std::optional<std::string>& path, relief::Graph* g, std::string* label, bool check = true);
void warn_quantised_heights(const relief::Graph& g, const std::string& label);

// One command of `relief`: its entry in `relief --help`, its own help, the options it takes and what runs it.
// commands() (main.cpp) is the one list of them: the help, the dispatch, "did you mean" and every command's option
// checks come from it, so each command's run() sees only arguments it knows.
struct Command {
  const char* name;
  const char* listing;               // its lines under "Commands:" in `relief --help`
  const char* help;                  // `relief NAME --help`
  std::vector<std::string> valued;   // options that take a value
  std::vector<std::string> flags;    // options that take none (besides -h and --help)
  int (*run)(const Args& a, const std::vector<std::string>& argv);
};
const std::vector<Command>& commands();
// Parses argv against the command's options, answers --help, refuses an unknown option (one message, with "did you
// mean"), then runs it. Unknown commands get "did you mean" from the same table.
int run_command(const std::string& name, const std::vector<std::string>& argv);

Command new_command();
Command render_command();
Command validate_command();
Command export_command();
Command graph_command();
Command methods_command();
Command trace_command();
Command bench_command();
Command fit_command();
Command bake_command();
Command convert_normals_command();
Command scene_command();
Command scene_stats_command();

}  // namespace relief::cli
