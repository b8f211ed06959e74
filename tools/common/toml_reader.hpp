// Reading TOML with errors that name the file, the key and the problem
// (ConfigError). Shared by every host-side configuration reader.
#pragma once

#include <toml++/toml.h>
#include <array>
#include <cmath>
#include <initializer_list>
#include <string>

#include "platform/types.hpp"
#include "tools/common/platform_config.hpp"

namespace sixdof {

/// `path` as written inside the file `file`: relative paths are relative to that file's folder.
inline std::string relative_to(const std::string& file, const std::string& path) {
  if (path.empty() || path[0] == '/') return path;
  const size_t slash = file.find_last_of('/');
  return (slash == std::string::npos ? std::string(".") : file.substr(0, slash)) + "/" + path;
}

/// Parses a file, turning a syntax error into a ConfigError with line and column.
toml::table parse_toml_file(const std::string& path);

class TomlReader {
 public:
  TomlReader(std::string file, const toml::table& root) : file_(std::move(file)), root_(root) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw ConfigError(file_ + ": " + where + ": " + what);
  }

  /// Rejects keys this version does not know, so a typo is not silently ignored.
  void only_keys(const toml::table& t, const std::string& where, std::initializer_list<const char*> keys) const {
    for (const auto& [key, value] : t) {
      bool known = false;
      for (const char* k : keys) known = known || key.str() == k;
      if (!known) fail(where, "unknown key '" + std::string(key.str()) + "'");
    }
  }

  const toml::table& table(const char* name, bool required = true) const {
    static const toml::table empty;
    const toml::node* n = root_.get(name);
    if (n == nullptr) {
      if (required) fail(std::string("[") + name + "]", "missing table");
      return empty;
    }
    if (!n->is_table())
      fail(std::string("[") + name + "]",
           n->is_array_of_tables() ? std::string("must be one table, not an array of tables ([[") + name + "]])"
                                   : "must be a table");
    return *n->as_table();
  }

  static std::string key_name(const char* table, const char* key) { return std::string("[") + table + "] " + key; }

  /// A string value; `choices` (if given) lists the accepted ones.
  std::string text(const toml::table& t, const char* table, const char* key,
                   std::initializer_list<const char*> choices = {}) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) fail(key_name(table, key), "missing");
    const auto v = n->value<std::string>();
    if (!v || !n->is_string()) fail(key_name(table, key), "must be a string");
    // A NUL would cut a path short at the system call: another file than the one written.
    if (v->find('\0') != std::string::npos) fail(key_name(table, key), "must not contain a NUL character (\\u0000)");
    if (choices.size() == 0) return *v;
    std::string list;
    for (const char* c : choices) {
      if (*v == c) return *v;
      list += list.empty() ? c : std::string(", ") + c;
    }
    fail(key_name(table, key), "must be one of " + list + ", not '" + *v + "'");
  }

  double number(const toml::node* n, const std::string& where) const {
    if (n == nullptr) fail(where, "missing");
    const auto v = n->value<double>();  // integers are accepted and converted
    if (!v || !(n->is_floating_point() || n->is_integer())) fail(where, "must be a number");
    if (!std::isfinite(*v)) fail(where, "must be finite");
    return *v;
  }

  double number(const toml::table& t, const char* table, const char* key) const {
    return number(t.get(key), key_name(table, key));
  }

  double positive(const toml::table& t, const char* table, const char* key) const {
    const double v = number(t, table, key);
    if (!(v > 0)) fail(key_name(table, key), "must be positive");
    return v;
  }

  /// A number from `lo` to `hi` (`unit` for the message).
  double number_in(const toml::table& t, const char* table, const char* key, double lo, double hi,
                   const char* unit = "") const {
    const double v = number(t, table, key);
    if (!(v >= lo && v <= hi))
      fail(key_name(table, key),
           "must be from " + readable(lo) + " to " + readable(hi) + (*unit ? " " : "") + unit + ", not " + readable(v));
    return v;
  }

  /// An integer key: a TOML integer from `lo` to `hi`. A float is refused even when it is whole (3.0):
  /// TOML tells the two apart, and a count is not a measurement.
  long integer(const toml::table& t, const char* table, const char* key, long lo, long hi) const {
    const std::string where = key_name(table, key);
    const toml::node* n = t.get(key);
    if (n == nullptr) fail(where, "missing");
    if (n->is_floating_point())
      fail(where, "must be an integer (write 3, not 3.0), not " + readable(*n->value<double>()));
    const auto v = n->value<int64_t>();
    if (!n->is_integer() || !v) fail(where, "must be an integer");
    if (*v < lo || *v > hi)
      fail(where, "must be from " + std::to_string(lo) + " to " + std::to_string(hi) + ", not " + std::to_string(*v));
    return long(*v);
  }

  template <size_t N>
  std::array<double, N> numbers(const toml::node* n, const std::string& where) const {
    if (n == nullptr) fail(where, "missing");
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(where, "must be an array of " + std::to_string(N) + " numbers");
    if (a->size() != N) fail(where, "must have " + std::to_string(N) + " numbers, has " + std::to_string(a->size()));
    std::array<double, N> out{};
    for (size_t i = 0; i < N; ++i) out[i] = number(a->get(i), where + "[" + std::to_string(i) + "]");
    return out;
  }

  std::array<Vector3<double>, kLegs> joints(const toml::table& t, const char* key) const {
    const std::string where = key_name("geometry", key);
    const toml::node* n = t.get(key);
    if (n == nullptr) fail(where, "missing");
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != kLegs) fail(where, "must be an array of 6 points [x, y, z]");
    std::array<Vector3<double>, kLegs> out;
    for (int i = 0; i < kLegs; ++i) {
      const auto p = numbers<3>(a->get(size_t(i)), where + "[" + std::to_string(i) + "]");
      out[i] = Vector3<double>(p[0], p[1], p[2]);
    }
    return out;
  }

 private:
  std::string file_;
  const toml::table& root_;
};

}  // namespace sixdof
