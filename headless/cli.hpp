// Shared pieces of the `autorvo` command-line tool.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/scene.hpp"

namespace arvo::cli {

/// Exit codes of every subcommand.
enum ExitCode : int { kOk = 0, kRuntimeFailure = 1, kUsage = 2, kInvalidInput = 3 };

/// Options shared by commands that load and run a scene.
struct SceneOptions {
  std::string scene_path;
  std::string method;                 ///< "" = the scene's
  std::optional<double> duration;     ///< s
  std::optional<std::int64_t> steps;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;      ///< key=value
  std::string assets_dir;             ///< "" = built-in types
  int threads = 0;                    ///< 0 = all cores
};

struct RunOptions {
  SceneOptions scene;
  std::string out_dir;                ///< "" = out/<scene stem>-<method>
  int record_every = 1;               ///< write every K-th step to trajectories.csv
  bool quiet = false;
};

/// Loads the scene and applies --method/--seed/--set/--duration. Throws InputErrors (exit 3) or
/// UsageError (exit 2).
Scene loadSceneWithOverrides(const SceneOptions& opt, std::vector<AgentType>& base_types);

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int runCommand(const RunOptions& opt, const std::string& command_line);
int validateCommand(const SceneOptions& opt);
int listMethodsCommand();
int listParamsCommand(bool json);
int schemaCommand();

/// Prints every error of an InputErrors to stderr, one per line.
void printInputErrors(const InputErrors& e);

}  // namespace arvo::cli
