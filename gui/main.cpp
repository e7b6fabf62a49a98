// autorvo-gui [SCENE] [options]: the interactive scene editor (docs/gui.md).
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "engine/data/scene_generator.hpp"
#include "gui/app.hpp"

namespace {

const char* kUsage =
    "usage: autorvo-gui [SCENE] [options]\n"
    "  --method NAME          navigation method (direct, autorvo, cnd, orca)\n"
    "  --set key=value        live parameter value (repeatable; see autorvo list-params)\n"
    "  --steps N              simulate N steps before the first frame\n"
    "  --play                 start playing\n"
    "  --inspect ID           select agent ID (inspector and overlays)\n"
    "  --size WxH             window size in pixels (default 1280x800)\n"
    "  --view x0,y0,x1,y1     initial view rectangle (m)\n"
    "  --tool select|agent|obstacle   initial editing tool\n"
    "  --types                open the agent-type editor\n"
    "  --generator FAMILY     open File > New from generator with FAMILY selected\n"
    "  --sample-horizon S     draw candidates S seconds ahead (default: the decision's H_c)\n"
    "  --frames N             exit after N frames (with --screenshot: write it at the last one)\n"
    "  --screenshot FILE.png  screenshot target (menu File > Screenshot, F12, --frames)\n"
    "  --steps-per-frame K    advance exactly K steps per frame while playing (reproducible)\n"
    "  --layout FILE.json     write widget rectangles and the camera (for scripted tests)\n"
    "  --monkey N             test: N random input actions, identities checked after each\n"
    "  --monkey-seed S        the monkey's seed (default 1)\n"
    "Exit codes: 0 ok, 2 usage, 3 invalid scene, 77 no display.\n";

bool parseInt(const char* s, long long& out) {
  char* end = nullptr;
  out = std::strtoll(s, &end, 10);
  return end && *end == '\0' && end != s;
}

}  // namespace

int main(int argc, char** argv) {
  arvo::gui::AppOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "autorvo-gui: " << name << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    long long n = 0;
    auto number = [&](const char* name, long long lo) {
      if (!parseInt(value(name), n) || n < lo) {
        std::cerr << "autorvo-gui: " << name << " expects an integer >= " << lo << "\n";
        std::exit(2);
      }
      return n;
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--method") {
      o.method = value("--method");
    } else if (a == "--set") {
      const std::string kv = value("--set");
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::cerr << "autorvo-gui: --set expects key=value, got '" << kv << "'\n";
        return 2;
      }
      o.sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else if (a == "--steps") {
      o.steps = static_cast<int>(number("--steps", 0));
    } else if (a == "--play") {
      o.play = true;
    } else if (a == "--inspect") {
      o.inspect = number("--inspect", 0);
    } else if (a == "--size") {
      const std::string s = value("--size");
      if (std::sscanf(s.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 320 ||
          o.height < 240) {
        std::cerr << "autorvo-gui: --size expects WxH with W >= 320, H >= 240\n";
        return 2;
      }
    } else if (a == "--view") {
      o.view = value("--view");
    } else if (a == "--tool") {
      o.tool = value("--tool");
      if (o.tool != "select" && o.tool != "agent" && o.tool != "obstacle") {
        std::cerr << "autorvo-gui: --tool expects select, agent or obstacle\n";
        return 2;
      }
    } else if (a == "--sample-horizon") {
      char* end = nullptr;
      const char* v = value("--sample-horizon");
      o.sample_horizon = std::strtod(v, &end);
      if (!end || *end != '\0' || !(o.sample_horizon <= 30.0)) {
        std::cerr << "autorvo-gui: --sample-horizon expects seconds (< 0: the decision's H_c)\n";
        return 2;
      }
    } else if (a == "--generator") {
      o.generator = value("--generator");
      if (!arvo::findGeneratorFamily(o.generator)) {
        std::cerr << "autorvo-gui: --generator: unknown family '" << o.generator
                  << "' (autorvo generate --list)\n";
        return 2;
      }
    } else if (a == "--types") {
      o.show_types = true;
    } else if (a == "--frames") {
      o.frames = static_cast<int>(number("--frames", 1));
    } else if (a == "--screenshot") {
      o.screenshot = value("--screenshot");
    } else if (a == "--steps-per-frame") {
      o.steps_per_frame = static_cast<int>(number("--steps-per-frame", 1));
    } else if (a == "--monkey") {
      o.monkey = static_cast<int>(number("--monkey", 1));
    } else if (a == "--monkey-seed") {
      o.monkey_seed = static_cast<std::uint64_t>(number("--monkey-seed", 0));
    } else if (a == "--layout") {
      o.layout = value("--layout");
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "autorvo-gui: unknown option " << a << "\n" << kUsage;
      return 2;
    } else if (o.scene.empty()) {
      o.scene = a;
    } else {
      std::cerr << "autorvo-gui: only one SCENE may be given\n";
      return 2;
    }
  }
  return arvo::gui::runApp(o);
}
