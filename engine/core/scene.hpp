// Scene files (JSON, schema_version 1). SI units inside; angles in files are degrees and their keys
// end in "_deg" (heading_deg, phi_max_deg, ...). See docs/scene-format.md.
#pragma once
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/agent_type.hpp"
#include "engine/core/params.hpp"
#include "engine/core/world.hpp"

namespace arvo {

/// One input error: where (file, JSON pointer or line:column) and what was expected.
struct InputError {
  std::string file;
  std::string pointer;  ///< JSON pointer ("/agents/3/type") or "" for syntax errors
  int line = 0;         ///< 1-based, for syntax errors and CSV rows; 0 when unknown
  int column = 0;
  std::string message;
  std::string format() const;  ///< "file:/agents/3/type: unknown type 'cra' (did you mean 'car'?)"
};

/// Thrown by loaders; carries every error found (the loader reports all of them at once).
class InputErrors : public std::runtime_error {
 public:
  explicit InputErrors(std::vector<InputError> errors);
  const std::vector<InputError>& errors() const { return errors_; }

 private:
  std::vector<InputError> errors_;
};

struct Scene {
  int schema_version = 1;
  std::string name;
  std::string description;          ///< free text for people; the simulator ignores it
  std::string path;                 ///< file it was loaded from ("" if built in code)
  std::uint64_t seed = 1;
  double dt = 1.0 / 30.0;           ///< s
  double control_interval = 0.1;    ///< s, a whole multiple of dt
  double duration = 30.0;           ///< s
  Vec2 bounds_min{-50, -50}, bounds_max{50, 50};
  std::vector<Polygon> obstacles;
  std::vector<AgentType> types;     ///< resolved: built-in assets, then scene overrides / new types
  std::vector<AgentDef> agents;
  std::string method = "autorvo";
  ParamSet params;                  ///< defaults overlaid with the scene's "params"
};

/// The built-in agent types (assets/types/*.json, embedded at build time).
std::vector<AgentType> builtinTypes();
/// Loads types from a directory of JSON files instead (one type per file).
std::vector<AgentType> loadTypesFromDirectory(const std::string& dir);

/// Parses a scene; throws InputErrors listing every problem. `file` names the source in messages.
Scene parseScene(const std::string& text, const std::string& file,
                 const std::vector<AgentType>& base_types);
/// Reads and parses a file (unreadable file -> InputErrors).
Scene loadScene(const std::string& path, const std::vector<AgentType>& base_types);
/// Serialises a scene back to JSON text (round-trips through parseScene).
std::string sceneToJson(const Scene& scene);

/// Builds a world from a scene (method not set; the caller picks it from the registry).
World makeWorld(const Scene& scene, int threads = 1);

/// The JSON schema of scene files, generated from the parameter table and type fields.
std::string sceneJsonSchema();

}  // namespace arvo
