// End to end: autorvo-gui under its own Xvfb, driven by real X input events (xdotool): place an
// agent, drag its goal, set weight a, store the parameters, run frames, save, take a screenshot,
// quit. Then the saved scene and the PNG are checked. Skipped (reason printed) without Xvfb or
// xdotool. Widget positions come from the app's --layout file, never from hard-coded pixels.
#include <doctest/doctest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <initializer_list>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include <stb_image.h>

#include "autorvo/registry.hpp"
#include "engine/core/scene.hpp"

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool onPath(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}

void sleepMs(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

struct Session {
  fs::path dir;
  int display = 0;
  pid_t xvfb = -1, gui = -1;
  Json layout;

  ~Session() {
    if (gui > 0) {
      ::kill(gui, SIGTERM);
      ::waitpid(gui, nullptr, 0);
    }
    if (xvfb > 0) {
      ::kill(xvfb, SIGTERM);
      ::waitpid(xvfb, nullptr, 0);
    }
  }

  static pid_t spawn(const std::string& cmd) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }

  bool startX() {
    for (int attempt = 0; attempt < 5; ++attempt) {
      display = 90 + static_cast<int>((::getpid() + attempt * 7) % 100);
      if (fs::exists("/tmp/.X11-unix/X" + std::to_string(display))) continue;
      xvfb = spawn("Xvfb :" + std::to_string(display) + " -screen 0 1280x800x24 -nolisten tcp >" +
                   (dir / "xvfb.log").string() + " 2>&1");
      for (int i = 0; i < 100; ++i) {
        if (fs::exists("/tmp/.X11-unix/X" + std::to_string(display))) return true;
        sleepMs(50);
      }
      ::kill(xvfb, SIGTERM);
      ::waitpid(xvfb, nullptr, 0);
      xvfb = -1;
    }
    return false;
  }

  std::string env() const { return "env DISPLAY=:" + std::to_string(display) + " "; }

  void xdo(const std::string& args) {
    const int rc = std::system((env() + "xdotool " + args).c_str());
    REQUIRE_MESSAGE(rc == 0, "xdotool " << args);
    sleepMs(150);
  }

  /// Re-reads the layout after the app has drawn at least `frames` more frames.
  void refresh(int frames = 3) {
    // Counted from the frame on disk now, so the state read back includes the last input event.
    int start = -1000000;
    for (int i = 0; i < 200; ++i) {
      try {
        const std::string text = readAll(dir / "layout.json");
        if (start < 0 && !text.empty()) start = Json::parse(text).value("frame", 0);
      } catch (...) {
      }
      if (start >= 0) break;
      sleepMs(50);
    }
    for (int i = 0; i < 200; ++i) {
      try {
        const std::string text = readAll(dir / "layout.json");
        if (!text.empty()) {
          Json j = Json::parse(text);
          if (j.value("frame", 0) >= start + frames) {
            layout = j;
            return;
          }
        }
      } catch (...) {
      }
      sleepMs(50);
    }
    FAIL("autorvo-gui stopped writing its layout file: " << readAll(dir / "gui.log"));
  }

  std::array<int, 2> widget(const std::string& name) {
    REQUIRE_MESSAGE(layout["widgets"].contains(name), "no widget " << name << " in the layout");
    const Json& r = layout["widgets"][name];
    return {static_cast<int>(std::lround(0.5 * (r[0].get<double>() + r[2].get<double>()))),
            static_cast<int>(std::lround(0.5 * (r[1].get<double>() + r[3].get<double>())))};
  }
  std::array<int, 2> px(double x, double y) {
    const double cx = layout["camera"]["centre"][0], cy = layout["camera"]["centre"][1];
    const double ppm = layout["camera"]["pixels_per_metre"];
    const double w = layout["width"], h = layout["height"];
    return {static_cast<int>(std::lround(0.5 * w + (x - cx) * ppm)),
            static_cast<int>(std::lround(0.5 * h - (y - cy) * ppm))};
  }
  void click(std::array<int, 2> p) {
    xdo("mousemove " + std::to_string(p[0]) + " " + std::to_string(p[1]));
    xdo("click 1");
    refresh();
  }
  void drag(std::array<int, 2> a, std::array<int, 2> b) {
    xdo("mousemove " + std::to_string(a[0]) + " " + std::to_string(a[1]));
    refresh(2);
    xdo("mousedown 1");
    refresh(2);
    for (int k = 1; k <= 4; ++k) {
      const int x = a[0] + (b[0] - a[0]) * k / 4, y = a[1] + (b[1] - a[1]) * k / 4;
      xdo("mousemove " + std::to_string(x) + " " + std::to_string(y));
      refresh(2);
    }
    xdo("mouseup 1");
    refresh();
  }
};

// A fresh folder for the case (temp/autorvo-NAME-PID) and an X server on it; false, with the
// reason as a message, when the case is skipped (a tool missing, or Xvfb would not start).
bool startSession(Session& s, const std::string& name, std::initializer_list<const char*> tools) {
  for (const char* tool : tools)
    if (!onPath(tool)) {
      MESSAGE("skipped: " << tool << " is not installed (apt-get install xvfb xdotool)");
      return false;
    }
  s.dir = fs::temp_directory_path() / ("autorvo-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(s.dir);
  fs::create_directories(s.dir);
  if (!s.startX()) {
    MESSAGE("skipped: Xvfb did not start: " << readAll(s.dir / "xvfb.log"));
    return false;
  }
  return true;
}

std::array<int, 3> rgbAt(const unsigned char* img, int w, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3;
  return {img[i], img[i + 1], img[i + 2]};
}

}  // namespace

TEST_CASE("gui end to end: place an agent, drag its goal, set weight a, run, save, screenshot") {
  Session s;
  if (!startSession(s, "gui-e2e", {"Xvfb", "xdotool"})) return;
  const fs::path scene = s.dir / "scene.json";
  fs::copy_file(std::string(AUTORVO_SOURCE_DIR) + "/scenes/head-on.json", scene);
  const fs::path shot = s.dir / "shot.png";
  s.gui = Session::spawn(s.env() + std::string(AUTORVO_GUI) + " " + scene.string() +
                         " --size 1280x800 --steps-per-frame 2 --layout " +
                         (s.dir / "layout.json").string() + " --screenshot " + shot.string() + " >" +
                         (s.dir / "gui.log").string() + " 2>&1");
  s.refresh(2);
  REQUIRE(s.layout["agents"] == 2);

  // 1. Place a car at (0, 6) with the agent tool.
  s.click(s.widget("tool:agent"));
  s.click(s.px(0, 6));
  CHECK(s.layout["agents"] == 3);
  CHECK(s.layout["dirty"] == true);
  // 2. Drag its goal handle (10 m ahead: (10, 6)) to (-8, 14) with the select tool.
  s.click(s.widget("tool:select"));
  s.drag(s.px(10, 6), s.px(-8, 14));
  // 3. Weight a: Ctrl+click turns the slider into a text field; type the value.
  const auto a = s.widget("param:autorvo.a");
  s.xdo("mousemove " + std::to_string(a[0]) + " " + std::to_string(a[1]));
  s.xdo("keydown ctrl click 1 keyup ctrl");
  s.refresh();
  s.xdo("key ctrl+a");
  s.xdo("type 4.5");
  s.xdo("key Return");
  s.refresh();
  s.click(s.widget("button:store-params"));
  // 4. Run some frames: Play, wait, Pause.
  s.click(s.widget("button:play"));
  // At least 30 steps, however slow the machine (frames advance 2 steps each while playing).
  for (int i = 0; i < 100 && s.layout["step"].get<int>() < 30; ++i) s.refresh(2);
  s.click(s.widget("button:play"));
  CHECK(s.layout["step"].get<int>() > 10);
  // 5. Save, screenshot, quit.
  s.click(s.widget("button:save"));
  CHECK(s.layout["dirty"] == false);
  s.click(s.widget("button:screenshot"));
  for (int i = 0; i < 100 && !fs::exists(shot); ++i) sleepMs(50);
  const auto q = s.widget("button:quit");
  s.xdo("mousemove " + std::to_string(q[0]) + " " + std::to_string(q[1]));
  s.xdo("click 1");
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 200 && !exited; ++i) {
    exited = ::waitpid(s.gui, &status, WNOHANG) == s.gui;
    if (!exited) sleepMs(50);
  }
  REQUIRE_MESSAGE(exited, "autorvo-gui did not quit: " << readAll(s.dir / "gui.log"));
  s.gui = -1;
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);

  // The saved scene.
  arvo::registerAll();
  const arvo::Scene saved = arvo::loadScene(scene.string(), arvo::builtinTypes());
  REQUIRE(saved.agents.size() == 3);
  const arvo::AgentDef& added = saved.agents[2];
  CHECK(added.id == 2);
  CHECK(added.type == "car");
  const double tol = 3.0 / s.layout["camera"]["pixels_per_metre"].get<double>();  // 3 px
  CHECK(std::abs(added.position.x - 0.0) < tol);
  CHECK(std::abs(added.position.y - 6.0) < tol);
  CHECK(std::abs(added.goal.x + 8.0) < tol);
  CHECK(std::abs(added.goal.y - 14.0) < tol);
  CHECK(saved.params.get("autorvo.a") == doctest::Approx(4.5));
  // The original agents are untouched.
  CHECK(saved.agents[0].position.x == doctest::Approx(-20.0));

  // The screenshot: full window, not blank, ground white, car blue present, the inspector's
  // green fan spaces (the new car is selected, so it is inspected).
  int w = 0, h = 0, n = 0;
  unsigned char* img = stbi_load(shot.string().c_str(), &w, &h, &n, 3);
  REQUIRE_MESSAGE(img != nullptr, "cannot read " << shot.string());
  CHECK(w == 1280);
  CHECK(h == 800);
  int white = 0, blue = 0, green = 0;
  const arvo::AgentType* car_type = nullptr;
  for (const auto& t : saved.types)
    if (t.name == "car") car_type = &t;
  REQUIRE(car_type);
  std::array<int, 3> carc{};
  for (int k = 0; k < 3; ++k) carc[k] = static_cast<int>(std::lround(car_type->color[k] * 255.0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto c = rgbAt(img, w, x, y);
      white += c[0] > 250 && c[1] > 250 && c[2] > 250;
      blue += std::abs(c[0] - carc[0]) <= 4 && std::abs(c[1] - carc[1]) <= 4 && std::abs(c[2] - carc[2]) <= 4;
      green += c[1] > c[0] + 25 && c[1] > c[2] + 25;
    }
  stbi_image_free(img);
  CHECK(white > 20000);
  CHECK(blue > 100);
  CHECK(green > 300);
  fs::remove_all(s.dir);
}

// File > Export run in the real window: the menu item, the dialog's folder field and its
// Compress (gzip) checkbox, the export on its worker thread, then an unwritable folder: the error
// comes back in the dialog and the app goes on.
TEST_CASE("gui end to end: File > Export run writes the run folder, an unwritable one an error") {
  Session s;
  if (!startSession(s, "gui-e2e-export", {"Xvfb", "xdotool"})) return;
  const fs::path scene = s.dir / "scene.json";
  fs::copy_file(std::string(AUTORVO_SOURCE_DIR) + "/scenes/head-on.json", scene);
  // In its own directory, as a user's export would go to out/ there by default.
  s.gui = Session::spawn("sh -c 'cd " + s.dir.string() + " && exec " + s.env() +
                         std::string(AUTORVO_GUI) + " " + scene.string() +
                         " --size 1280x800 --steps 45 --layout " + (s.dir / "layout.json").string() +
                         " >gui.log 2>&1'");
  s.refresh(2);
  REQUIRE(s.layout["step"] == 45);
  auto exportTo = [&](const fs::path& folder, bool compress) {
    s.click(s.widget("menu:file"));
    s.click(s.widget("menu:export-run"));
    s.click(s.widget("popup:export-folder"));
    // Select all, each key held across frames (ImGui 1.86 misses a press and release in one).
    s.xdo("keydown ctrl");
    s.xdo("keydown a");
    s.xdo("keyup a");
    s.xdo("keyup ctrl");
    s.xdo("type " + folder.string());
    s.refresh();
    if (compress) s.click(s.widget("popup:export-compress"));
    s.click(s.widget("popup:export"));
  };
  const fs::path run = s.dir / "exported";
  exportTo(run, true);
  for (int i = 0; i < 200 && !fs::exists(run / "metrics.json"); ++i) sleepMs(50);
  REQUIRE_MESSAGE(fs::exists(run / "metrics.json"), readAll(s.dir / "gui.log"));
  CHECK(fs::exists(run / "trajectories.csv.gz"));
  CHECK_FALSE(fs::exists(run / "trajectories.csv"));
  const Json rj = Json::parse(readAll(run / "run.json"));
  CHECK(rj["scene"] == scene.string());
  CHECK(rj["steps"] == 45);
  CHECK(rj["method"] == "autorvo");
  const Json mj = Json::parse(readAll(run / "metrics.json"));
  CHECK(mj["agents"] == 2);
  CHECK(mj["steps"] == 45);

  // Under a regular file: no folder can be made there. The dialog comes back with the reason.
  const fs::path blocked = s.dir / "scene.json" / "run";
  exportTo(blocked, false);
  for (int i = 0; i < 100 && readAll(s.dir / "gui.log").find("cannot create the run folder") ==
                                 std::string::npos;
       ++i)
    s.refresh(2);
  CHECK(readAll(s.dir / "gui.log").find("cannot create the run folder '" + blocked.string()) !=
        std::string::npos);
  s.refresh();
  CHECK(s.layout["widgets"].contains("popup:export"));  // the dialog is open again
  s.click(s.widget("popup:export-cancel"));
  CHECK_FALSE(s.layout["widgets"].contains("popup:export"));
  const auto q = s.widget("button:quit");
  s.xdo("mousemove " + std::to_string(q[0]) + " " + std::to_string(q[1]));
  s.xdo("click 1");
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 200 && !exited; ++i) {
    exited = ::waitpid(s.gui, &status, WNOHANG) == s.gui;
    if (!exited) sleepMs(50);
  }
  REQUIRE_MESSAGE(exited, "autorvo-gui did not quit: " << readAll(s.dir / "gui.log"));
  s.gui = -1;
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  fs::remove_all(s.dir);
}

// The window monkey (issue 21): autorvo-gui --monkey feeds random input to ImGui's IO (clicks on
// widgets and anywhere, drags of agents, handles, sliders and fields, Ctrl+click typing of
// values such as nan and 1e300, menus, shortcuts, the wheel) and checks after every action that
// undo all gives back the scene as opened and that save + open gives the same scene
// (gui/monkey_check.hpp). This hits the real widgets and handlers of gui/app.cpp, which the
// model monkey (test_gui_monkey.cpp) only mirrors. AUTORVO_GUI_MONKEY_ACTIONS (default 200) and
// AUTORVO_GUI_MONKEY_SEED (default 1) choose the run.
TEST_CASE("gui monkey: random input in the real window keeps undo-all and save/load identities") {
  auto env = [](const char* name, long long fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::atoll(v) : fallback;
  };
  const long long actions = env("AUTORVO_GUI_MONKEY_ACTIONS", 200), seed = env("AUTORVO_GUI_MONKEY_SEED", 1);
  MESSAGE("window monkey: seed " << seed << ", " << actions << " actions");
  Session s;
  if (!startSession(s, "gui-monkey-e2e", {"Xvfb"})) return;
  fs::create_directories(s.dir / "scenes");  // File > Open lists scenes/ (relative to the cwd)
  for (const char* name : {"head-on.json", "bottleneck.json", "intersection.json"})
    fs::copy_file(std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + name, s.dir / "scenes" / name);
  fs::copy_file(s.dir / "scenes" / "bottleneck.json", s.dir / "scene.json");
  // The monkey may Save As "untitled.json" or take screenshots: run it in its own directory.
  s.gui = Session::spawn("sh -c 'cd " + s.dir.string() + " && exec " + s.env() + std::string(AUTORVO_GUI) +
                         " scene.json --size 1280x800 --steps-per-frame 1 --monkey " +
                         std::to_string(actions) + " --monkey-seed " + std::to_string(seed) +
                         " >gui.log 2>&1'");
  int status = 0;
  bool exited = false;
  // Up to 2 s per action (ASan, a loaded machine, scenes the monkey grew to 100+ agents).
  const long long limit_ms = 120000 + 2000 * actions;
  for (long long i = 0; i < limit_ms / 50 && !exited; ++i) {
    exited = ::waitpid(s.gui, &status, WNOHANG) == s.gui;
    if (!exited) sleepMs(50);
  }
  REQUIRE_MESSAGE(exited, "autorvo-gui --monkey did not finish: " << readAll(s.dir / "gui.log"));
  s.gui = -1;
  const std::string log = readAll(s.dir / "gui.log");
  const auto summary = log.find("autorvo-gui --monkey: " + std::to_string(actions) + " actions");
  CHECK_MESSAGE(WIFEXITED(status), log);
  CHECK_MESSAGE(WEXITSTATUS(status) == 0, log.substr(log.size() > 4000 ? log.size() - 4000 : 0));
  REQUIRE_MESSAGE(summary != std::string::npos, log.substr(log.size() > 4000 ? log.size() - 4000 : 0));
  MESSAGE(log.substr(summary, log.find('\n', summary) - summary));
  CHECK(log.find("identities hold after every action") != std::string::npos);
  CHECK(log.find("FAILED") == std::string::npos);
  fs::remove_all(s.dir);
}
