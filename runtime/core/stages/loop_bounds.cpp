#include "core/stages/loop_bounds.hpp"

#include <cctype>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

namespace relief::stage_loops {

namespace {

struct Token {
  std::string text;
  int line = 1;
};

// Comments become spaces (newlines kept, so lines stay where they were).
std::string strip_comments(const std::string& s) {
  std::string out = s;
  for (size_t i = 0; i < out.size(); ++i) {
    if (out.compare(i, 2, "//") == 0) {
      while (i < out.size() && out[i] != '\n') out[i++] = ' ';
    } else if (out.compare(i, 2, "/*") == 0) {
      size_t end = out.find("*/", i + 2);
      end = end == std::string::npos ? out.size() : end + 2;
      for (; i < end; ++i)
        if (out[i] != '\n') out[i] = ' ';
      --i;
    }
  }
  return out;
}

bool ident_start(char c) { return std::isalpha((unsigned char)c) || c == '_' || c == '$'; }
bool ident_char(char c) { return std::isalnum((unsigned char)c) || c == '_' || c == '.'; }

std::vector<Token> tokenize(const std::string& src) {
  static const char* ops[] = {"<<=", ">>=", "<=", ">=", "==", "!=", "++", "--", "+=", "-=", "*=", "/=", "%=",
                              "&=",  "|=",  "^=", "&&", "||", "<<", ">>"};
  std::string s = strip_comments(src);
  std::vector<Token> out;
  int line = 1;
  for (size_t i = 0; i < s.size();) {
    char c = s[i];
    if (c == '\n') {
      ++line, ++i;
      continue;
    }
    if (std::isspace((unsigned char)c)) {
      ++i;
      continue;
    }
    size_t j = i + 1;
    if (ident_start(c)) {
      while (j < s.size() && (ident_char(s[j]) || (c == '$' && s[j] == '='))) ++j;
      // `$a==b` is one placeholder; an identifier ends at a dot only inside a `$` name.
      if (c != '$') {
        j = i + 1;
        while (j < s.size() && (std::isalnum((unsigned char)s[j]) || s[j] == '_')) ++j;
      }
    } else if (std::isdigit((unsigned char)c) || (c == '.' && j < s.size() && std::isdigit((unsigned char)s[j]))) {
      while (j < s.size() && (std::isalnum((unsigned char)s[j]) || s[j] == '.' ||
                              ((s[j] == '+' || s[j] == '-') && (s[j - 1] == 'e' || s[j - 1] == 'E'))))
        ++j;
    } else {
      for (const char* op : ops)
        if (s.compare(i, std::char_traits<char>::length(op), op) == 0) {
          j = i + std::char_traits<char>::length(op);
          break;
        }
    }
    out.push_back({s.substr(i, j - i), line});
    i = j;
  }
  return out;
}

std::optional<long> int_literal(const std::string& t) {
  if (t.empty() || !std::isdigit((unsigned char)t[0])) return std::nullopt;
  std::string x = t;
  if (x.back() == 'u' || x.back() == 'U') x.pop_back();
  try {
    size_t n = 0;
    long v = std::stol(x, &n, 0);
    if (n != x.size()) return std::nullopt;
    return v;
  } catch (...) {
    return std::nullopt;
  }
}

const std::string kHow =
    "bound it by a constant and break early, as Relief's stages do: for (int i = 0; i < 64; ++i) { if (i >= n) break; ... }";

struct Checker {
  const std::vector<Token>& t;
  const Names& names;
  std::vector<Problem> problems;
  std::set<std::string> used;

  void problem(int line, const std::string& m) { problems.push_back({line, m}); }

  // The value of a bound's tokens [a, b): a literal (with a sign), a constant, or a parameter's macro (its lowest
  // value when `low`, else its highest).
  std::optional<long> value(size_t a, size_t b, bool low) {
    long sign = 1;
    if (b - a == 2 && (t[a].text == "-" || t[a].text == "+")) sign = t[a].text == "-" ? -1 : 1, ++a;
    if (b - a != 1) return std::nullopt;
    const std::string& x = t[a].text;
    if (auto v = int_literal(x)) return sign * *v;
    if (auto it = names.constants.find(x); it != names.constants.end()) return sign * it->second;
    if (auto it = names.params.find(x); it != names.params.end()) {
      used.insert(x);
      return sign * (low == (sign > 0) ? it->second.first : it->second.second);
    }
    return std::nullopt;
  }

  size_t match(size_t i, const char* open, const char* close) const {
    int depth = 0;
    for (size_t k = i; k < t.size(); ++k) {
      if (t[k].text == open) ++depth;
      if (t[k].text == close && --depth == 0) return k;
    }
    return t.size();
  }

  // The end of the statement starting at i (its last token).
  size_t statement_end(size_t i) const {
    if (i >= t.size()) return t.size();
    if (t[i].text == "{") return match(i, "{", "}");
    int depth = 0;
    for (size_t k = i; k < t.size(); ++k) {
      if (t[k].text == "(" || t[k].text == "{") ++depth;
      if (t[k].text == ")" || t[k].text == "}") --depth;
      if (depth <= 0 && t[k].text == ";") return k;
    }
    return t.size();
  }

  // One `for` at token i: its iterations (nullopt when not bounded) and the last token of its body.
  std::optional<long> for_loop(size_t i, size_t* body_end) {
    int line = t[i].line;
    *body_end = i;
    auto refuse = [&](const std::string& why) -> std::optional<long> {
      problem(line, "this for loop " + why + "; " + kHow);
      return std::nullopt;
    };
    if (i + 1 >= t.size() || t[i + 1].text != "(") return refuse("has no header");
    size_t close = match(i + 1, "(", ")");
    if (close >= t.size()) return refuse("has no closing ')'");
    *body_end = statement_end(close + 1);
    std::vector<std::pair<size_t, size_t>> parts;
    size_t from = i + 2;
    int depth = 0;
    for (size_t k = i + 2; k < close; ++k) {
      if (t[k].text == "(") ++depth;
      if (t[k].text == ")") --depth;
      if (depth == 0 && t[k].text == ";") parts.push_back({from, k}), from = k + 1;
    }
    parts.push_back({from, close});
    if (parts.size() != 3) return refuse("does not have three parts");
    auto [ia, ib] = parts[0];
    if (ib - ia < 4 || t[ia].text != "int" || t[ia + 2].text != "=") return refuse("does not start with int I = A");
    std::string var = t[ia + 1].text;
    auto start = value(ia + 3, ib, true);
    if (!start) return refuse("starts " + var + " at something other than a constant");
    auto [ca, cb] = parts[1];
    std::optional<long> bound;
    bool inclusive = false;
    if (cb - ca >= 3 && t[ca].text == var && (t[ca + 1].text == "<" || t[ca + 1].text == "<=")) {
      inclusive = t[ca + 1].text == "<=";
      bound = value(ca + 2, cb, false);
    } else if (cb - ca >= 3 && t[cb - 1].text == var && (t[cb - 2].text == ">" || t[cb - 2].text == ">=")) {
      inclusive = t[cb - 2].text == ">=";
      bound = value(ca, cb - 2, false);
    } else {
      return refuse("does not test " + var + " < B");
    }
    if (!bound) return refuse("compares " + var + " with something other than a constant or a parameter's @define");
    auto [xa, xb] = parts[2];
    std::optional<long> step;
    if (xb - xa == 2 && ((t[xa].text == "++" && t[xa + 1].text == var) || (t[xa].text == var && t[xa + 1].text == "++"))) step = 1;
    else if (xb - xa == 3 && t[xa].text == var && t[xa + 1].text == "+=") step = int_literal(t[xa + 2].text);
    if (!step || *step <= 0) return refuse("does not step " + var + " up by a positive constant");
    for (size_t k = close + 1; k <= *body_end && k < t.size(); ++k) {
      if (t[k].text != var) continue;
      static const std::set<std::string> assign = {"=", "+=", "-=", "*=", "/=", "%=", "++", "--", "<<=", ">>=", "&=", "|=", "^="};
      bool after = k + 1 < t.size() && assign.count(t[k + 1].text);
      bool before = t[k - 1].text == "++" || t[k - 1].text == "--";
      if (after || before) {
        problem(t[k].line, "the body of the for loop at line " + std::to_string(line) + " assigns its variable " + var + "; " + kHow);
        return std::nullopt;
      }
    }
    long span = *bound - *start + (inclusive ? 1 : 0);
    return span <= 0 ? 0 : (span + *step - 1) / *step;
  }

  void run() {
    std::vector<std::pair<size_t, long>> open;  // (body end, iterations of it and the loops around it)
    for (size_t i = 0; i < t.size(); ++i) {
      while (!open.empty() && open.back().first < i) open.pop_back();
      const std::string& x = t[i].text;
      if (x == "while" || x == "do") {
        problem(t[i].line, "a `" + x + "` loop: Relief cannot bound it; " + kHow);
        continue;
      }
      if (x != "for") continue;
      size_t end = i;
      auto n = for_loop(i, &end);
      if (!n) continue;
      long outer = open.empty() ? 1 : open.back().second;
      long all = *n > kMaxNestedIterations || outer * *n > kMaxNestedIterations ? kMaxNestedIterations + 1 : outer * *n;
      const std::string lower = "; lower the bound (llvmpipe stops any loop after 65535 iterations, a GPU does not)";
      if (*n > kMaxLoopIterations)
        problem(t[i].line, "this for loop runs up to " + std::to_string(*n) + " times, more than " + std::to_string(kMaxLoopIterations) + lower);
      else if (all > kMaxNestedIterations)
        problem(t[i].line, "this for loop and the loops around it run up to " + std::to_string(outer) + " x " + std::to_string(*n) +
                               " times, more than " + std::to_string(kMaxNestedIterations) + " in all" + lower);
      open.push_back({end, all});
    }
  }
};

}  // namespace

void collect_constants(const std::string& glsl, std::map<std::string, long>* out) {
  static const std::regex def(R"(^\s*#\s*define\s+([A-Za-z_]\w*)\s+(\d+)[uU]?\s*$)");
  static const std::regex cst(R"(\bconst\s+(?:int|uint)\s+([A-Za-z_]\w*)\s*=\s*(\d+)[uU]?\s*;)");
  std::istringstream in(strip_comments(glsl));
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, def) || std::regex_search(line, m, cst)) {
      if (auto v = int_literal(m[2].str())) (*out)[m[1].str()] = *v;
    }
  }
}

std::vector<Problem> check(const std::string& glsl, const Names& names, std::vector<std::string>* used_params) {
  std::vector<Token> tokens = tokenize(glsl);
  Checker c{tokens, names, {}, {}};
  c.run();
  if (used_params) used_params->assign(c.used.begin(), c.used.end());
  return c.problems;
}

}  // namespace relief::stage_loops
