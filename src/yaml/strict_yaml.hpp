// The one strict YAML reader of reldyn's files (setup, scenario, sweep, robot configuration):
// unknown keys, missing keys, wrong types, non-finite or out-of-range values are errors, and
// every error is one line "FILE: 'key.path' problem". Internal to the libraries that read files.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "reldyn/core/names.hpp"
#include "reldyn/core/types.hpp"

namespace reldyn::yaml {

class Reader {
 public:
  // Loads `path`; throws reldyn::Error "cannot open <what> file 'path'" or
  // "path: malformed YAML at line N: ...".
  static Reader load(const std::string& path, const std::string& what);

  const YAML::Node& root() const { return root_; }
  const std::string& file() const { return file_; }

  // "FILE: 'key' problem" ("FILE: problem" for the empty key), control characters shown as '?'.
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

  // A mapping whose keys are all in `allowed` and include every one of `required`.
  void keys(const YAML::Node& node, const std::string& key, const std::set<std::string>& allowed,
            const std::set<std::string>& required = {}) const;
  double number(const YAML::Node& node, const std::string& key) const;
  double positive(const YAML::Node& node, const std::string& key) const;
  double non_negative(const YAML::Node& node, const std::string& key) const;
  int integer(const YAML::Node& node, const std::string& key, int lower, int upper) const;
  bool boolean(const YAML::Node& node, const std::string& key) const;
  std::string text(const YAML::Node& node, const std::string& key) const;  // non-empty
  // A list of `size` numbers (size 0: any non-empty length).
  VectorX vector(const YAML::Node& node, const std::string& key, int size) const;
  // A non-empty list (at most 1000 values) of numbers > lower (strict) or >= lower.
  std::vector<double> numbers(const YAML::Node& node, const std::string& key, double lower, bool strict) const;
  // One string or a list of strings.
  std::vector<std::string> strings(const YAML::Node& node, const std::string& key) const;
  // A file name, resolved relative to this file's folder (absolute names stay).
  std::string path(const YAML::Node& node, const std::string& key) const;
  // {position: [x, y, z], axes: {x: [...], y: [...]}}: orthonormal x, y; z = x × y.
  Pose pose(const YAML::Node& node, const std::string& key) const;
  // {x: [...], y: [...]}: a rotation's columns x and y (orthonormal); z = x × y.
  Matrix3 axes(const YAML::Node& node, const std::string& key) const;
  // One of `options`.
  std::string choice(const YAML::Node& node, const std::string& key, const std::vector<std::string>& options) const;
  // One of an enum's names (reldyn/core/names.hpp).
  template <typename Enum>
  Enum choice(const YAML::Node& node, const std::string& key) const {
    return enum_from_name<Enum>(choice(node, key, enum_names<Enum>()));
  }

  // "a.b" ("b" when a is empty).
  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }
  // A mapping key or scalar as one line of text.
  static std::string one_line(const YAML::Node& node);

 private:
  Reader(std::string file, YAML::Node root) : file_(std::move(file)), root_(std::move(root)) {}
  std::string file_;
  YAML::Node root_;
};

}  // namespace reldyn::yaml
