// Helpers shared by the CLI's subcommands: strict parsing of numeric options and JSON output
// of Eigen objects (matrices as row-major nested lists).
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "reldyn/core/types.hpp"
#include "reldyn/setup/dual_arm_setup.hpp"

namespace reldyn::cli {

// "v1,v2,..." -> vector. Throws reldyn::Error naming the option and the bad entry.
VectorX parse_vector(const std::string& option, const std::string& text);

// The same, or zeros when the option was not given; the length must be `size`.
VectorX vector_option(const std::string& option, const std::string& text, Eigen::Index size);

nlohmann::json to_json(const Eigen::Ref<const MatrixX>& m);   // nested rows
nlohmann::json vector_json(const Eigen::Ref<const VectorX>& v);  // flat list

// "kdl" | "mujoco" | "fast" (the --backend option). Throws reldyn::Error otherwise.
ArmBackend parse_backend(const std::string& name);

// Subcommand registration: each adds itself to the app with its own callback.
void add_terms_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_sim_command(CLI::App& app);
void add_sweep_command(CLI::App& app);

}  // namespace reldyn::cli
