#include "cli_common.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "reldyn/core/error.hpp"

namespace reldyn::cli {

VectorX parse_vector(const std::string& option, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string token = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::string where = option + " entry " + std::to_string(values.size() + 1);
    if (token.find_first_not_of(" \t") == std::string::npos) throw Error(where + " is empty");
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || std::string(end).find_first_not_of(" \t") != std::string::npos) {
      throw Error(where + " '" + token + "' is not a number");
    }
    if (!std::isfinite(value) || errno == ERANGE) throw Error(where + " '" + token + "' is not finite");
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return Eigen::Map<const VectorX>(values.data(), static_cast<Eigen::Index>(values.size()));
}

VectorX vector_option(const std::string& option, const std::string& text, Eigen::Index size) {
  if (text.empty()) return VectorX::Zero(size);
  VectorX v = parse_vector(option, text);
  if (v.size() != size) {
    throw Error(option + " has " + std::to_string(v.size()) + " values, expected " + std::to_string(size));
  }
  return v;
}

nlohmann::json to_json(const Eigen::Ref<const MatrixX>& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json vector_json(const Eigen::Ref<const VectorX>& v) {
  return nlohmann::json(std::vector<double>(v.data(), v.data() + v.size()));
}

ArmBackend parse_backend(const std::string& name) {
  if (name == "kdl") return ArmBackend::kdl;
  if (name == "mujoco") return ArmBackend::mujoco;
  if (name == "fast") return ArmBackend::fast;
  throw Error("unknown backend '" + name + "' (kdl, mujoco or fast)");
}

}  // namespace reldyn::cli
