#include "strict_yaml.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "reldyn/core/error.hpp"

namespace reldyn::yaml {

namespace fs = std::filesystem;

namespace {

std::string without_control_characters(std::string text) {
  for (char& c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return text;
}

std::string number_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

Reader Reader::load(const std::string& path, const std::string& what) {
  std::error_code ec;  // e.g. a name too long for the file system: not a file either
  if (!fs::is_regular_file(path, ec)) throw Error("cannot open " + what + " file '" + without_control_characters(path) + "'");
  try {
    return Reader(path, YAML::LoadFile(path));
  } catch (const YAML::Exception& e) {
    Reader(path, YAML::Node()).fail("", "malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

void Reader::fail(const std::string& key, const std::string& problem) const {
  throw Error(without_control_characters(file_ + ": " + (key.empty() ? "" : "'" + key + "' ") + problem));
}

std::string Reader::one_line(const YAML::Node& node) {
  return node.IsScalar() ? without_control_characters(node.Scalar()) : "<not a scalar>";
}

void Reader::keys(const YAML::Node& node, const std::string& key, const std::set<std::string>& allowed,
                  const std::set<std::string>& required) const {
  if (!node.IsMap()) fail(key, "must be a mapping");
  for (const auto& item : node) {
    if (!item.first.IsScalar() || !allowed.count(item.first.Scalar())) fail(join(key, one_line(item.first)), "is not a known key");
  }
  for (const std::string& name : required) {
    if (!node[name]) fail(join(key, name), "is missing");
  }
}

double Reader::number(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(key, "must be a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "must be a number, got '" + one_line(node) + "'");
  }
  if (!std::isfinite(v)) fail(key, "must be finite, got '" + one_line(node) + "'");
  return v;
}

double Reader::positive(const YAML::Node& node, const std::string& key) const {
  const double v = number(node, key);
  if (!(v > 0)) fail(key, "must be > 0, got " + number_text(v));
  return v;
}

double Reader::non_negative(const YAML::Node& node, const std::string& key) const {
  const double v = number(node, key);
  if (!(v >= 0)) fail(key, "must be >= 0, got " + number_text(v));
  return v;
}

int Reader::integer(const YAML::Node& node, const std::string& key, int lower, int upper) const {
  const double v = number(node, key);
  if (v != std::floor(v) || v < lower || v > upper) {
    fail(key, "must be an integer in " + std::to_string(lower) + ".." + std::to_string(upper) + ", got " + number_text(v));
  }
  return static_cast<int>(v);
}

bool Reader::boolean(const YAML::Node& node, const std::string& key) const {
  try {
    if (node.IsScalar()) return node.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(key, "must be true or false");
}

std::string Reader::text(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar() || node.Scalar().empty()) fail(key, "must be a non-empty string");
  return node.Scalar();
}

VectorX Reader::vector(const YAML::Node& node, const std::string& key, int size) const {
  if (!node.IsSequence() || node.size() == 0 || (size > 0 && static_cast<int>(node.size()) != size)) {
    fail(key, size > 0 ? "must be a list of " + std::to_string(size) + " numbers" : "must be a non-empty list of numbers");
  }
  VectorX v(node.size());
  for (std::size_t i = 0; i < node.size(); ++i) v(i) = number(node[i], key + "[" + std::to_string(i) + "]");
  return v;
}

std::vector<double> Reader::numbers(const YAML::Node& node, const std::string& key, double lower, bool strict) const {
  if (!node.IsSequence() || node.size() == 0) fail(key, "must be a non-empty list of numbers");
  if (node.size() > 1000) fail(key, "has more than 1000 values");
  std::vector<double> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    const double v = number(node[i], k);
    if (strict ? !(v > lower) : !(v >= lower)) fail(k, (strict ? "must be > " : "must be >= ") + number_text(lower) + ", got " + number_text(v));
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> Reader::strings(const YAML::Node& node, const std::string& key) const {
  if (!node.IsSequence()) return {text(node, key)};
  if (node.size() == 0) fail(key, "must be a string or a non-empty list of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < node.size(); ++i) out.push_back(text(node[i], key + "[" + std::to_string(i) + "]"));
  return out;
}

std::string Reader::path(const YAML::Node& node, const std::string& key) const {
  const fs::path name = text(node, key);
  return name.is_absolute() ? name.string() : (fs::path(file_).parent_path() / name).lexically_normal().string();
}

Pose Reader::pose(const YAML::Node& node, const std::string& key) const {
  keys(node, key, {"position", "axes"}, {"position", "axes"});
  Pose p;
  p.position = vector(node["position"], key + ".position", 3);
  p.rotation = axes(node["axes"], key + ".axes");
  return p;
}

Matrix3 Reader::axes(const YAML::Node& node, const std::string& key) const {
  keys(node, key, {"x", "y"}, {"x", "y"});
  const Vector3 x = vector(node["x"], key + ".x", 3);
  const Vector3 y = vector(node["y"], key + ".y", 3);
  if (std::abs(x.norm() - 1) > 1e-6 || std::abs(y.norm() - 1) > 1e-6 || std::abs(x.dot(y)) > 1e-6) {
    fail(key, "x and y must be orthonormal");
  }
  Matrix3 r;
  r << x, y, x.cross(y);
  return r;
}

std::string Reader::choice(const YAML::Node& node, const std::string& key, const std::vector<std::string>& options) const {
  const std::string v = text(node, key);
  for (const std::string& option : options) {
    if (option == v) return v;
  }
  fail(key, "must be one of " + choices_text(options) + ", got '" + one_line(node) + "'");
}

}  // namespace reldyn::yaml
