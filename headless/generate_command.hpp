// `autorvo generate FAMILY --seed N ... --out SCENE.json` and `autorvo generate --list [--json]`
// (headless/generate_command.cpp): scenes from engine/data/scene_generator.hpp.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace arvo::cli {

struct GenerateCommand {
  std::string family;
  std::optional<std::uint64_t> seed;
  int agents = 0;
  double density = 0.0;
  std::string mix;                 ///< "car=0.3,pedestrian=0.7"
  std::vector<std::string> knobs;  ///< "name=value"
  std::string out;
  std::string method = "autorvo";
  bool list = false;
  bool json = false;
  bool quiet = false;
  CLI::App* cmd = nullptr;
  void add(CLI::App& app);
  int dispatch() const;  ///< -1 when not selected
};

}  // namespace arvo::cli
