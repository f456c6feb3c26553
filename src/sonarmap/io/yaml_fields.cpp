#include "sonarmap/io/detail/yaml_fields.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sonarmap::io {

std::string withLine(const YAML::Node& node, const std::string& context) {
  if (node.Mark().line < 0) return context;
  return context + " (line " + std::to_string(node.Mark().line + 1) + ")";
}

namespace {

// Offset of the first byte that is not well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates,
// nothing above U+10FFFF), or npos. YAML text is Unicode, and the config printer writes strings as
// JSON, which refuses anything else, so such bytes are rejected when read, not when printed. (Escapes
// cannot bring them back: yaml-cpp refuses "\ud800" itself and encodes "\xff" as U+00FF.)
size_t firstInvalidUtf8(const std::string& s) {
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(s[i]); };
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = byte(i);
    size_t n;
    unsigned char lo = 0x80, hi = 0xBF;  // range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 2;
      if (c == 0xE0) lo = 0xA0;  // overlong
      if (c == 0xED) hi = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 3;
      if (c == 0xF0) lo = 0x90;  // overlong
      if (c == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      return i;
    }
    if (i + n >= s.size()) return i;  // truncated sequence
    for (size_t k = 1; k <= n; ++k) {
      const unsigned char b = byte(i + k);
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xBF)) return i;
    }
    i += n + 1;
  }
  return std::string::npos;
}

// The 1-based line of byte `offset`.
int lineOf(const std::string& text, size_t offset) {
  int line = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

char hexDigit(unsigned v) { return "0123456789abcdef"[v & 15]; }

void requireUtf8Text(const std::string& text, const std::string& context) {
  const size_t bad = firstInvalidUtf8(text);
  if (bad == std::string::npos) return;
  const unsigned b = static_cast<unsigned char>(text[bad]);
  throw YamlError(context + ": line " + std::to_string(lineOf(text, bad)) + ": byte 0x" + hexDigit(b >> 4) + hexDigit(b) +
                  " is not valid UTF-8 (YAML text must be UTF-8)");
}

std::string where(const YAML::Node& node, const std::string& context, const std::string& key) {
  return withLine(node, context + (key.empty() ? "" : "." + key));
}

template <class T>
T scalar(const YAML::Node& parent, const std::string& key, const std::string& context, const char* type) {
  const YAML::Node n = parent[key];
  // A missing key is an invalid node, on which yaml-cpp's type queries throw its own message.
  if (!n.IsDefined()) throw YamlError(where(parent, context, key) + ": missing (" + type + " required)");
  if (!n.IsScalar()) throw YamlError(where(n.IsDefined() ? n : parent, context, key) + ": expected " + type);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw YamlError(where(n, context, key) + ": expected " + type + ", got '" + n.Scalar() + "'");
  }
}

double finiteCheck(double v, const YAML::Node& parent, const std::string& key, const std::string& context) {
  if (!std::isfinite(v)) throw YamlError(where(parent[key], context, key) + ": must be finite");
  return v;
}

}  // namespace

YAML::Node loadYamlFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw YamlError(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw YamlError(path + ": cannot read");
  return loadYamlText(text.str(), path);
}

YAML::Node loadYamlText(const std::string& text, const std::string& context) {
  requireUtf8Text(text, context);
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw YamlError(context + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw YamlError(context + ": " + e.what());
  }
}

void requireKeys(const YAML::Node& node, std::initializer_list<const char*> allowed, const std::string& context) {
  if (!node.IsMap()) throw YamlError(where(node, context, "") + ": expected a mapping");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      throw YamlError(where(kv.first, context, key) + ": unknown key (allowed: " + list + ")");
    }
  }
}

double readDouble(const YAML::Node& node, const std::string& key, const std::string& context) {
  return finiteCheck(scalar<double>(node, key, context, "a number"), node, key, context);
}
double readDouble(const YAML::Node& node, const std::string& key, const std::string& context, double fallback) {
  return node[key].IsDefined() ? readDouble(node, key, context) : fallback;
}
int readInt(const YAML::Node& node, const std::string& key, const std::string& context) {
  return scalar<int>(node, key, context, "an integer");
}
int readInt(const YAML::Node& node, const std::string& key, const std::string& context, int fallback) {
  return node[key].IsDefined() ? readInt(node, key, context) : fallback;
}
bool readBool(const YAML::Node& node, const std::string& key, const std::string& context, bool fallback) {
  return node[key].IsDefined() ? scalar<bool>(node, key, context, "true or false") : fallback;
}
std::string readString(const YAML::Node& node, const std::string& key, const std::string& context) {
  return scalar<std::string>(node, key, context, "a string");
}
std::string readString(const YAML::Node& node, const std::string& key, const std::string& context,
                       const std::string& fallback) {
  return node[key].IsDefined() ? readString(node, key, context) : fallback;
}
std::vector<double> readDoubles(const YAML::Node& node, const std::string& key, const std::string& context) {
  const YAML::Node n = node[key];
  if (!n.IsSequence()) throw YamlError(where(n.IsDefined() ? n : node, context, key) + ": expected a list of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < n.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsScalar()) throw YamlError(where(n[i], context, item) + ": expected a number");
    double v;
    try {
      v = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw YamlError(where(n[i], context, item) + ": expected a number, got '" + n[i].Scalar() + "'");
    }
    if (!std::isfinite(v)) throw YamlError(where(n[i], context, item) + ": must be finite");
    out.push_back(v);
  }
  return out;
}

}  // namespace sonarmap::io
