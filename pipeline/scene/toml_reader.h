// TableReader: reads the keys of one TOML table with errors that name the file, the
// line and the key, and rejects unknown keys. Shared by the scene, pattern and golden
// set readers; private to drape_pipeline (toml++ is not part of its interface).
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "pipeline/scene/scene_error.h"
#include "sim/core/types.h"

namespace drape::toml_input {

enum class Range { any, positive, non_negative };

inline std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
  }
}

// a TOML number (integer or float) as a Real; the node must be a number
inline Real number_of(const toml::node& n) { return n.is_integer() ? Real(*n.value<std::int64_t>()) : *n.value<double>(); }

inline std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

inline std::string fmt(Real x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Reads the keys of one table; every key asked for becomes known, and finish() rejects
// the rest, listing the known ones.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string prefix, const std::string& file)
      : table_(table), prefix_(std::move(prefix)), file_(file) {}

  /// The line the table starts on.
  int line() const { return static_cast<int>(table_.source().begin.line); }

  std::string key_name(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

  [[noreturn]] void fail(const std::string& key, const toml::node* at,
                         const std::string& message) const {
    const int line = at ? static_cast<int>(at->source().begin.line)
                        : static_cast<int>(table_.source().begin.line);
    throw SceneError(file_, line, key_name(key), message);
  }

  const toml::node* find(const std::string& key) {
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
    return table_.get(key);
  }

  Real number(const std::string& key, std::optional<Real> fallback, Range range,
              const char* unit) {
    const toml::node* n = find(key);
    const std::string what = expected(range, unit);
    if (n == nullptr) {
      if (fallback) return *fallback;
      fail(key, nullptr, "missing required key; expected " + what);
    }
    if (!n->is_number()) fail(key, n, "expected " + what + ", got " + type_name(*n));
    const Real x = number_of(*n);
    check_range(key, n, x, range, what);
    return x;
  }

  std::int64_t integer(const std::string& key, std::optional<std::int64_t> fallback,
                       std::int64_t min_value, std::int64_t max_value) {
    const toml::node* n = find(key);
    const std::string what =
        "an integer from " + std::to_string(min_value) + " to " + std::to_string(max_value);
    if (n == nullptr) {
      if (fallback) return *fallback;
      fail(key, nullptr, "missing required key; expected " + what);
    }
    if (!n->is_integer()) fail(key, n, "expected " + what + ", got " + type_name(*n));
    const std::int64_t x = *n->value<std::int64_t>();
    if (x < min_value || x > max_value) fail(key, n, "expected " + what + ", got " + std::to_string(x));
    return x;
  }

  std::optional<Vec3> vec3(const std::string& key, const char* unit) {
    const toml::node* n = find(key);
    if (n == nullptr) return std::nullopt;
    const std::string what = std::string("an array of 3 numbers (") + unit + ")";
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != 3)
      fail(key, n, "expected " + what + ", got " +
                       (a ? "an array of " + std::to_string(a->size()) : type_name(*n)));
    Vec3 out;
    for (size_t c = 0; c < 3; ++c) {
      const toml::node& e = (*a)[c];
      if (!e.is_number()) fail(key, &e, "expected " + what + ", got " + type_name(e) + " inside");
      out[static_cast<Index>(c)] = number_of(e);
      if (!std::isfinite(out[static_cast<Index>(c)])) fail(key, &e, "expected finite numbers");
      // positions within 1,000 km, angles within 1e6 degrees, accelerations within 1e6 m/s^2:
      // anything larger is a typo, and turns into infinities or lost precision downstream
      if (std::abs(out[static_cast<Index>(c)]) > kMaxVectorComponent)
        fail(key, &e, "expected numbers of magnitude at most 1e6 (" + std::string(unit) + "), got " + fmt(out[static_cast<Index>(c)]));
    }
    return out;
  }
  static constexpr Real kMaxVectorComponent = 1e6;

  bool boolean(const std::string& key, bool fallback) {
    const toml::node* n = find(key);
    if (n == nullptr) return fallback;
    if (!n->is_boolean()) fail(key, n, "expected true or false, got " + type_name(*n));
    return *n->value<bool>();
  }

  // an sRGB colour: three numbers in [0, 1]
  Vec3 color(const std::string& key, const Vec3& fallback) {
    const std::optional<Vec3> c = vec3(key, "sRGB red, green, blue in [0, 1]");
    if (!c) return fallback;
    if ((c->array() < 0).any() || (c->array() > 1).any())
      fail(key, find(key), "expected sRGB red, green, blue in [0, 1]");
    return *c;
  }

  std::optional<std::string> string(const std::string& key) {
    const toml::node* n = find(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_string()) fail(key, n, "expected a string, got " + type_name(*n));
    return *n->value<std::string>();
  }

  // one of the allowed strings; the first is the default when the key is absent
  std::string choice(const std::string& key, const std::vector<std::string>& allowed) {
    const std::string s = string(key).value_or(allowed.front());
    if (std::find(allowed.begin(), allowed.end(), s) != allowed.end()) return s;
    std::string list;
    for (std::size_t k = 0; k < allowed.size(); ++k)
      list += (k == 0 ? "" : k + 1 == allowed.size() ? " or " : ", ") + ("\"" + allowed[k] + "\"");
    fail(key, find(key), "expected " + list + ", got \"" + s + "\"");
  }

  // one of the allowed names, as its value; the first is the default when the key is absent
  template <class E>
  E choice(const std::string& key, const std::vector<std::pair<std::string, E>>& allowed) {
    std::vector<std::string> names;
    for (const auto& a : allowed) names.push_back(a.first);
    const std::string s = choice(key, names);
    for (const auto& a : allowed)
      if (a.first == s) return a.second;
    return allowed.front().second;
  }

  // each element of a string array, checked against the allowed values
  std::vector<std::string> choices(const std::string& key, const std::vector<std::string>& allowed) {
    std::vector<std::string> out;
    const toml::node* n = find(key);
    if (n == nullptr) return out;
    const std::string what = "an array of strings from: " + join(allowed);
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(key, n, "expected " + what + ", got " + type_name(*n));
    for (const toml::node& e : *a) {
      const std::optional<std::string> s = e.value<std::string>();
      if (!e.is_string()) fail(key, &e, "expected " + what + ", got " + type_name(e) + " inside");
      if (std::find(allowed.begin(), allowed.end(), *s) == allowed.end())
        fail(key, &e, "expected " + what + ", got '" + *s + "'");
      out.push_back(*s);
    }
    return out;
  }

  const toml::table* table(const std::string& key, bool required) {
    const toml::node* n = find(key);
    if (n == nullptr) {
      if (required) fail(key, nullptr, "missing required table [" + key_name(key) + "]");
      return nullptr;
    }
    if (!n->is_table()) fail(key, n, "expected a table, got " + type_name(*n));
    return n->as_table();
  }

  // rejects every key that no getter asked for
  void finish() const {
    for (auto&& [k, node] : table_) {
      const std::string key(k.str());
      if (std::find(known_.begin(), known_.end(), key) == known_.end())
        fail(key, &node, "unknown key; known keys here: " + join(known_));
    }
  }

  const std::string& file() const { return file_; }

  /// `path` (the value of `key`, found at `at`) resolved against the folder of the file this
  /// table came from when relative; fails naming the key when no such regular file exists.
  std::string existing_file(const std::string& key, const std::string& path, const toml::node* at) const {
    std::filesystem::path p(path);
    if (p.is_relative()) p = std::filesystem::path(file_).parent_path() / p;
    if (!std::filesystem::is_regular_file(p)) fail(key, at, "no such file: " + p.string());
    return p.string();
  }

 private:
  static std::string expected(Range range, const char* unit) {
    const std::string u = std::string(" (") + unit + ")";
    switch (range) {
      case Range::positive: return "a positive number" + u;
      case Range::non_negative: return "a non-negative number" + u;
      default: return "a number" + u;
    }
  }

  void check_range(const std::string& key, const toml::node* n, Real x, Range range,
                   const std::string& what) const {
    const bool ok = std::isfinite(x) && (range == Range::any ||
                                         (range == Range::positive && x > 0) ||
                                         (range == Range::non_negative && x >= 0));
    if (!ok) fail(key, n, "expected " + what + ", got " + fmt(x));
  }

  const toml::table& table_;
  std::string prefix_;
  const std::string& file_;
  std::vector<std::string> known_;
};

// an array of tables at key, each read by `each` with its own reader
template <typename Each>
inline void read_table_array(TableReader& r, const std::string& key, const std::string& prefix, Each&& each) {
  const toml::node* n = r.find(key);
  if (n == nullptr) return;
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables())
    r.fail(key, n, "expected an array of tables, got " + type_name(*n));
  for (size_t k = 0; k < a->size(); ++k) {
    TableReader t(*(*a)[k].as_table(), prefix + "[" + std::to_string(k) + "]", r.file());
    each(t, k);
    t.finish();
  }
}

// the TOML text of file `shown` parsed; a syntax error is a SceneError naming the file
// and the line
inline toml::table parse_toml_text(const std::string& text, const std::string& shown) {
  try {
    return toml::parse(text, shown);
  } catch (const toml::parse_error& e) {
    throw SceneError(shown, static_cast<int>(e.source().begin.line), "", "TOML syntax error: " + std::string(e.description()));
  }
}

// the bytes of a file ("" when it cannot be read)
inline std::string file_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// a whole TOML file; a missing file or a syntax error is a SceneError naming the file
// (and the line), `what` saying what the file should have been
inline toml::table parse_toml_file(const std::string& file, const std::string& what) {
  if (!std::filesystem::is_regular_file(file)) throw SceneError(file, 0, "", "no such " + what);
  return parse_toml_text(file_text(file), file);
}

}  // namespace drape::toml_input
