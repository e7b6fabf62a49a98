// autorvo-gui: the window (GLFW + Dear ImGui + the shared renderer). All editing and simulation
// logic lives in arvo_gui_model (editor_model.hpp, simulation.hpp); this layer only maps input to
// those calls and draws.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace arvo::gui {

struct AppOptions {
  std::string scene;                 ///< scene to open ("" = new scene)
  std::string method;                ///< overrides the scene's method ("" = keep)
  std::vector<std::pair<std::string, std::string>> sets;  ///< --set name=value (live parameters)
  int width = 1280, height = 800;    ///< window size (px)
  int frames = -1;                   ///< exit after this many frames (-1: run until closed)
  std::string screenshot;            ///< PNG written at exit with --frames; the menu's target
  int steps = 0;                     ///< simulate this many steps before the first frame
  bool play = false;                 ///< start playing
  int steps_per_frame = 0;           ///< > 0: advance exactly this many steps per drawn frame
  long long inspect = -1;            ///< select this agent id at start (inspector)
  std::string layout;                ///< write widget rectangles + camera here (tests, JSON)
  bool show_types = false;           ///< open the agent-type editor at start
  std::string generator;             ///< open File > New from generator with this family selected
  std::string tool;                  ///< initial tool: select, agent, obstacle
  std::string view;                  ///< "x0,y0,x1,y1" initial view (m); "" = fit
  double sample_horizon = -1.0;      ///< candidates drawn after this many s (< 0: H_c)
  /// > 0: the window monkey (tests/gui/test_gui_e2e.cpp): this many random input actions (mouse,
  /// drags, keys, typing) fed to ImGui's IO, the identities of gui/monkey_check.hpp checked after
  /// each; exit 0 when they all hold, 1 (with the seed and action) when one breaks.
  int monkey = 0;
  std::uint64_t monkey_seed = 1;
};

/// Runs the editor. Returns the process exit code: 0 ok, 2 usage, 3 bad input, 77 no display.
int runApp(const AppOptions& options);

}  // namespace arvo::gui
