// Structured diagnostics: what went wrong, where (file, node, port or field), and what was expected.
#pragma once
#include <string>
#include <vector>

namespace relief {

struct Diagnostic {
  enum class Severity { Error, Warning };
  Severity severity = Severity::Error;
  std::string code;       // stable class: "unknown-node-type", "type-mismatch", "cycle", ...
  std::string file;       // material file (or "<embedded default>")
  int node = -1;          // node id, -1 when the problem is not tied to a node
  std::string node_type;
  std::string port;
  std::string field;      // JSON field or parameter name
  int line = 0;           // line in `file` (stage files), 0 when not tied to a line
  std::string message;
};

using Diagnostics = std::vector<Diagnostic>;

// "file[:line]: node N (type) port P: message" — the part for an absent node/port/field is left out.
std::string format(const Diagnostic& d);
bool has_errors(const Diagnostics& ds);

}  // namespace relief
