// GUI monkey test, model layer (issue 21, part 4): thousands of random editor actions from a fixed
// seed, and after every action two identities:
//   (a) undo all gives back the scene exactly as it was last loaded (sceneToJson byte equality),
//       and redoing as many steps returns exactly to the current scene;
//   (b) save + load gives the same scene (or, for a scene the loader would reject, Save refuses
//       and leaves the file alone).
// Both are checked on a copy of the Editor (history included; gui/monkey_check.cpp, shared with
// the window monkey), so the checks never change the document, its history or the merge state of
// a drag in progress; scenes are compared as JSON and field by field, bit for bit. Undoing a copy
// costs O(history) per action, not O(actions): a load starts a new history, and the history is
// bounded (Editor::kUndoLimit; the monkey reopens a scene before it fills up).
//
// Layer: every action calls what the window code (gui/app.cpp) calls for that input: Editor
// (editor_model.hpp) for edits, selection, undo/redo, save and open; Simulation for play, step,
// reset, scrub, method, seed and every parameter slider; the App's rules are mirrored (viewport
// edits only at t = 0, a changed revision resets the world, a drag is several calls then
// endMerge). Values are what the widgets can produce: slider values in the widget's range, and
// typed values (Ctrl+click turns any ImGui slider or drag into a text field, unclamped) that
// include 0, negatives, huge numbers, inf and nan. ImGui itself is not exercised here: the
// window-level monkey (tests/gui/test_gui_e2e.cpp, autorvo-gui --monkey) does that.
//
// AUTORVO_MONKEY_SEED (default 20261224) and AUTORVO_MONKEY_ACTIONS (default 2000, the CI slice)
// choose the run; scripts/gui_monkey runs the long one. A failure prints the seed, the action
// index and the actions before it.
#include <doctest/doctest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "autorvo/registry.hpp"
#include "gui/editor_model.hpp"
#include "gui/monkey_check.hpp"
#include "gui/scene_view.hpp"
#include "gui/simulation.hpp"

namespace fs = std::filesystem;
using namespace arvo;
using namespace arvo::gui;

namespace {

constexpr double kDeg = 57.29577951308232;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t envNumber(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v, &end, 10);
  return end && *end == '\0' ? n : fallback;
}

/// splitmix64: the same stream on every platform and standard library.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double u() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double in(double a, double b) { return a + (b - a) * u(); }
  int below(int n) { return n <= 0 ? 0 : static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  bool chance(double p) { return u() < p; }
  template <class T>
  const T& pick(const std::vector<T>& v) { return v[static_cast<std::size_t>(below(static_cast<int>(v.size())))]; }
};

std::string json(const Editor& e) { return sceneToJson(e.scene()); }

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string fmt(Vec2 v) { return "(" + fmt(v.x) + ", " + fmt(v.y) + ")"; }

// A crash (assert, segfault) or a sanitizer report ends the process before doctest can print
// anything of ours, so the current action is kept in a buffer that a signal handler and the
// sanitizers' death callback write to stderr.
char g_crash_context[512] = "";
struct sigaction g_old_abrt, g_old_segv, g_old_fpe;
void writeCrashContext() {
  const char head[] = "\ngui monkey died at ";
  (void)!::write(2, head, sizeof head - 1);
  (void)!::write(2, g_crash_context, std::strlen(g_crash_context));
  (void)!::write(2, "\n", 1);
}
void onCrash(int sig) {
  writeCrashContext();
  const struct sigaction& old = sig == SIGABRT ? g_old_abrt : sig == SIGSEGV ? g_old_segv : g_old_fpe;
  ::sigaction(sig, &old, nullptr);
  ::raise(sig);
}
}  // namespace
extern "C" void __sanitizer_set_death_callback(void (*)(void)) __attribute__((weak));
namespace {
void installCrashContext() {
  struct sigaction sa {};
  sa.sa_handler = onCrash;
  ::sigaction(SIGABRT, &sa, &g_old_abrt);
  ::sigaction(SIGSEGV, &sa, &g_old_segv);
  ::sigaction(SIGFPE, &sa, &g_old_fpe);
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(writeCrashContext);
}


// Small committed scenes (the simulation steps stay cheap under ASan).
const std::vector<std::string> kScenes = {"head-on.json", "car-crossing-pedestrians.json",
                                          "bottleneck.json", "intersection.json", "roundabout.json",
                                          "narrow-street.json", "traffic-3.json"};

struct Monkey {
  Rng rng;
  std::uint64_t seed;
  fs::path dir;
  Editor ed;
  Simulation sim;
  std::uint64_t sim_revision = ~0ull;
  bool playing = false;
  Scene baseline_scene;  // the scene as last loaded
  std::vector<std::string> files;  // scenes the monkey may open (copies; Save may overwrite them)
  std::deque<std::string> recent;  // the last actions, for the failure message
  std::map<std::string, int> counts;
  std::set<std::string> params_touched;
  std::size_t param_cursor = 0;
  int saves_ok = 0, saves_refused = 0, checks = 0, forced_loads = 0;
  int check_saved = 0, check_refused = 0;  // the per-action save + load identity
  int index = -1;
  std::string note;  // what the App would show in its status line (ignored, kept for the log)

  explicit Monkey(std::uint64_t s) : rng{s}, seed(s) {
    dir = fs::temp_directory_path() / ("autorvo-gui-monkey-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const std::string& name : kScenes) {
      const fs::path copy = dir / name;
      fs::copy_file(std::string(AUTORVO_SOURCE_DIR) + "/scenes/" + name, copy);
      files.push_back(copy.string());
    }
    ed.open(files[0]);
    documentChanged();
  }
  ~Monkey() { fs::remove_all(dir); }

  std::string context() const {
    std::ostringstream os;
    os << "monkey seed " << seed << " (AUTORVO_MONKEY_SEED), action " << index << "; last actions:";
    for (const std::string& r : recent) os << "\n  " << r;
    return os.str();
  }

  // ---- the App's rules (gui/app.cpp) ----
  bool editable() const { return sim.world().stepCount() == 0 && sim.atLiveEnd(); }
  void resetSim() {  // App::resetSim
    try {
      sim.reset(ed.scene());
    } catch (const std::exception& e) {
      note = std::string("cannot build the world: ") + e.what();
    }
    sim_revision = ed.revision();
    playing = false;
  }
  void documentChanged() {  // App::documentChanged
    try {
      sim.load(ed.scene());
    } catch (const std::exception& e) {
      note = std::string("cannot build the world: ") + e.what();
    }
    sim_revision = ed.revision();
    playing = false;
    baseline_scene = ed.scene();
  }
  void frame() {  // App::syncSimulation with --steps-per-frame 1..3
    if (ed.revision() != sim_revision) resetSim();
    if (playing) sim.run(1 + rng.below(3));
  }

  // ---- values the widgets produce ----
  /// A value typed into a Ctrl+clicked field: usually plausible, sometimes hostile.
  double typed(double plausible_lo, double plausible_hi) {
    switch (rng.below(14)) {
      case 0: return 0.0;
      case 1: return -0.0;
      case 2: return -rng.in(0.0, 1e3);
      case 3: return rng.chance(0.5) ? 1e300 : -1e300;
      case 4: return rng.chance(0.5) ? kInf : -kInf;
      case 5: return kNaN;
      default: return rng.in(plausible_lo, plausible_hi);
    }
  }
  /// A drag widget: the current value moved by mouse pixels, clamped to [lo, hi] like ImGui's
  /// DragScalar with bounds; 1 in 10 a typed value instead.
  double dragged(double v, double speed, double lo, double hi) {
    if (rng.chance(0.1)) return typed(lo, hi);
    const double out = v + speed * rng.in(-200.0, 200.0);
    return lo < hi ? std::clamp(out, lo, hi) : out;
  }
  Vec2 worldPoint(double margin = 5.0) {
    const Scene& s = ed.scene();
    return {rng.in(s.bounds_min.x - margin, s.bounds_max.x + margin),
            rng.in(s.bounds_min.y - margin, s.bounds_max.y + margin)};
  }
  AgentId randomAgent() {
    const auto& a = ed.scene().agents;
    return a.empty() ? -1 : a[static_cast<std::size_t>(rng.below(static_cast<int>(a.size())))].id;
  }
  AgentId selected() const {
    return ed.selectedAgents().size() == 1 ? *ed.selectedAgents().begin() : -1;
  }
  /// Selects one agent as a click would; -1 if there is none.
  AgentId clickAgent() {
    const AgentId id = randomAgent();
    if (id >= 0) ed.selectAgent(id);
    return id;
  }
  std::vector<std::string> typeNames(bool with_agent_types) const {
    std::vector<std::string> out;
    for (const AgentType& t : ed.scene().types)
      if (with_agent_types || t.name.find('#') == std::string::npos) out.push_back(t.name);
    return out;
  }

  /// One random change of the Agent types window's fields (App::typeDynamics: the same fields,
  /// ranges and scales).
  std::string typeField(AgentType& t) {
    struct F {
      const char* name;
      double AgentType::*m;
      double lo, hi, scale;
      bool car_only;
    };
    static const F fields[] = {
        {"v_max", &AgentType::v_max, 0.05, 60.0, 1, false},
        {"a_max", &AgentType::a_max, 0.05, 20.0, 1, false},
        {"b_max", &AgentType::b_max, 0.05, 20.0, 1, false},
        {"phi_max", &AgentType::phi_max, 0.01, 1.55, kDeg, true},
        {"phi_rate_max", &AgentType::phi_rate_max, 0.01, 6.0, kDeg, true},
        {"wheelbase", &AgentType::wheelbase, 0.1, 20.0, 1, true},
        {"width", &AgentType::width, 0.05, 10.0, 1, false},
        {"body_x_min", &AgentType::body_x_min, -20.0, 20.0, 1, false},
        {"body_x_max", &AgentType::body_x_max, -20.0, 20.0, 1, false},
        {"bounding_radius", &AgentType::bounding_radius, 0.05, 20.0, 1, false},
    };
    const int k = rng.below(12);
    if (k == 10) {
      t.type_code = 1 + rng.below(100);
      return "type_code " + std::to_string(t.type_code);
    }
    if (k == 11) {
      for (float& c : t.color) c = static_cast<float>(rng.u());
      return "colour";
    }
    const F& f = fields[k];
    if (f.car_only && t.motion != MotionModel::Car) return "(no " + std::string(f.name) + ")";
    const double a = f.lo * f.scale, b = f.hi * f.scale;
    const double shown = dragged(t.*f.m * f.scale, 0.01 * (b - a) / 10.0, a, b);
    t.*f.m = shown / f.scale;
    return std::string(f.name) + " " + fmt(t.*f.m);
  }

  // ---- the actions ----
  using Action = std::function<std::string()>;
  struct Entry {
    const char* name;
    int weight;
    Action run;
  };
  std::vector<Entry> actions;

  void defineActions() {
    actions = {
        {"click-select", 6,
         [&] {
           const Vec2 p = worldPoint();
           ed.selectAt(p, rng.chance(0.2), rng.in(0.05, 1.0));
           return "click " + fmt(p);
         }},
        {"select-agent", 8,
         [&] {
           const AgentId id = randomAgent();
           ed.selectAgent(id, rng.chance(0.3));
           return "select agent " + std::to_string(id);
         }},
        {"box-select", 3,
         [&] {
           const Vec2 a = worldPoint(), b = worldPoint();
           ed.selectBox(a, b, rng.chance(0.3));
           return "box " + fmt(a) + " " + fmt(b);
         }},
        {"select-all", 1,
         [&] {
           ed.selectAll();  // Ctrl+A
           if (ed.selectedAgents().size() != ed.scene().agents.size())
             FAIL("Ctrl+A left agents unselected\n" << context());
           return std::string("select all");
         }},
        {"select-obstacle", 2,
         [&] {
           const int n = static_cast<int>(ed.scene().obstacles.size());
           const int k = rng.below(n + 1) - (rng.chance(0.1) ? n + 2 : 0);
           ed.selectObstacle(k);
           return "select obstacle " + std::to_string(k);
         }},
        {"add-agent", 6,
         [&] {
           if (!editable()) return std::string("add: blocked (running)");
           if (ed.scene().agents.size() > 60) return std::string("add: skipped (60 agents)");
           const auto types = typeNames(false);
           const std::string t = rng.pick(types);
           const Vec2 p = worldPoint();
           const double h = rng.chance(0.3) ? 0.0 : rng.in(-M_PI, M_PI);
           ed.addAgent(t, p, h);  // the Agent tool: click (heading 0) or drag (atan2)
           ed.endMerge();
           return "add " + t + " at " + fmt(p);
         }},
        {"move-drag", 10,
         [&] {
           if (!editable()) return std::string("move: blocked (running)");
           const AgentId id = rng.chance(0.7) ? clickAgent() : randomAgent();
           if (id < 0) return std::string("move: no agent");
           const bool goals = rng.chance(0.3);
           const int n = 1 + rng.below(6);
           for (int i = 0; i < n; ++i) ed.moveSelected({rng.in(-2, 2), rng.in(-2, 2)}, goals);
           ed.endMerge();
           return "drag selection (" + std::to_string(ed.selectedAgents().size()) + ") " +
                  std::to_string(n) + " moves" + (goals ? " with goals" : "");
         }},
        {"rotate-drag", 6,
         [&] {
           if (!editable()) return std::string("rotate: blocked (running)");
           const AgentId id = clickAgent();
           if (id < 0) return std::string("rotate: no agent");
           const int n = 1 + rng.below(5);
           for (int i = 0; i < n; ++i) {
             const AgentDef* a = ed.findAgent(id);
             const Vec2 w = a->position + Vec2{rng.in(-5, 5), rng.in(-5, 5)};
             if (norm(w - a->position) > 1e-6)
               ed.setHeading(id, std::atan2(w.y - a->position.y, w.x - a->position.x));
           }
           ed.endMerge();
           return "rotate agent " + std::to_string(id);
         }},
        {"goal-drag", 6,
         [&] {
           if (!editable()) return std::string("goal: blocked (running)");
           const AgentId id = clickAgent();
           if (id < 0) return std::string("goal: no agent");
           const int n = 1 + rng.below(5);
           for (int i = 0; i < n; ++i) ed.setGoal(id, worldPoint(2.0));
           ed.endMerge();
           return "drag goal of " + std::to_string(id);
         }},
        {"delete", 3,
         [&] {
           const int n = ed.deleteSelected();
           return "delete (" + std::to_string(n) + ")";
         }},
        {"duplicate", 3,
         [&] {
           if (ed.scene().agents.size() > 60) return std::string("duplicate: skipped (60 agents)");
           const int n = ed.duplicateSelected();
           return "duplicate (" + std::to_string(n) + ")";
         }},
        {"agent-fields", 10,
         [&] {
           // The Selection panel's widgets (usable while running: the world resets).
           const AgentId id = clickAgent();
           if (id < 0) return std::string("fields: no agent");
           const AgentDef a = *ed.findAgent(id);
           const int ti = typeIndexOf(ed.scene(), a.type);
           const AgentType* t = ti >= 0 ? &ed.scene().types[static_cast<std::size_t>(ti)] : nullptr;
           std::string what;
           switch (rng.below(8)) {
             case 0: {
               const Vec2 p{dragged(a.position.x, 0.05, 0, 0), dragged(a.position.y, 0.05, 0, 0)};
               ed.editAgent(id, "position", [&](AgentDef& d) { d.position = p; }, "pos");
               what = "position " + fmt(p);
               break;
             }
             case 1: {
               const double hd = dragged(a.heading * kDeg, 0.5, 0, 0);
               ed.setHeading(id, hd / kDeg);
               what = "heading " + fmt(hd) + " deg";
               break;
             }
             case 2: {
               const double sp = dragged(a.speed, 0.05, t ? -t->v_reverse : 0.0, 60.0);
               ed.editAgent(id, "speed", [&](AgentDef& d) { d.speed = sp; }, "speed");
               what = "speed " + fmt(sp);
               break;
             }
             case 3: {
               if (!t || t->motion != MotionModel::Car) return std::string("steering: not a car");
               const double st = dragged(a.steer * kDeg, 0.2, -t->phi_max * kDeg, t->phi_max * kDeg);
               ed.editAgent(id, "steering", [&](AgentDef& d) { d.steer = st / kDeg; }, "steer");
               what = "steering " + fmt(st) + " deg";
               break;
             }
             case 4: {
               const Vec2 g{dragged(a.goal.x, 0.05, 0, 0), dragged(a.goal.y, 0.05, 0, 0)};
               ed.setGoal(id, g);
               what = "goal " + fmt(g);
               break;
             }
             case 5: {
               const double tol = dragged(a.goal_tolerance, 0.02, 0.05, 20.0);
               ed.editAgent(id, "goal tolerance", [&](AgentDef& d) { d.goal_tolerance = tol; }, "tol");
               what = "goal tolerance " + fmt(tol);
               break;
             }
             case 6: {
               const double ps = dragged(a.preferred_speed, 0.05, 0.0, 60.0);
               ed.editAgent(id, "preferred speed", [&](AgentDef& d) { d.preferred_speed = ps; }, "pref");
               what = "preferred speed " + fmt(ps);
               break;
             }
             case 7: {
               const auto types = typeNames(false);
               const std::string ty = rng.pick(types);
               ed.setAgentType(id, ty);  // the type combo
               what = "type " + ty;
               break;
             }
           }
           if (rng.chance(0.7)) ed.endMerge();  // else the next action may continue the drag
           return "agent " + std::to_string(id) + " " + what;
         }},
        {"agent-override", 4,
         [&] {
           const AgentId id = clickAgent();
           if (id < 0) return std::string("override: no agent");
           if (rng.chance(0.25)) {
             ed.clearAgentOverride(id);
             return "clear overrides of " + std::to_string(id);
           }
           const AgentDef* a = ed.findAgent(id);
           AgentType ty = ed.scene().types[static_cast<std::size_t>(typeIndexOf(ed.scene(), a->type))];
           const std::string what = typeField(ty);
           ed.editAgentOverride(id, [&](AgentType& t) {  // App::selectionFields, "Overrides"
             const std::string n = t.name;
             t = ty;
             t.name = n;
           }, "ovr");
           if (rng.chance(0.7)) ed.endMerge();
           return "override " + std::to_string(id) + " " + what;
         }},
        {"type-fields", 5,
         [&] {
           const auto names = typeNames(true);
           const std::string name = rng.pick(names);
           AgentType ty = ed.scene().types[static_cast<std::size_t>(typeIndexOf(ed.scene(), name))];
           const std::string what = typeField(ty);
           ed.editType(name, "edit type " + name, [&](AgentType& t) { t = ty; }, "typefields");
           if (rng.chance(0.7)) ed.endMerge();
           return "type " + name + " " + what;
         }},
        {"new-type", 1,
         [&] {
           const auto names = typeNames(true);
           const std::string base = rng.pick(names);
           const std::string name = rng.chance(0.2) ? "" : "t" + std::to_string(rng.below(6));
           const bool ok = ed.addType(name, base);
           return "new type '" + name + "' from " + base + (ok ? "" : " (refused)");
         }},
        {"ctmat", 6,
         [&] {
           const auto names = typeNames(true);
           const std::string name = rng.pick(names);
           const AgentType& t = ed.scene().types[static_cast<std::size_t>(typeIndexOf(ed.scene(), name))];
           const auto circles = t.shape.circles;
           const int nc = static_cast<int>(circles.size());
           const int ne = static_cast<int>(t.shape.edges.size());
           switch (rng.below(5)) {
             case 0: {
               const Circle last = circles.empty() ? Circle{{0, 0}, 0.3} : circles.back();
               ed.addTypeCircle(name, Circle{last.c + Vec2{0.3, 0.0}, last.r});  // "Add circle"
               return "add circle to " + name;
             }
             case 1: {
               const int k = rng.below(nc + 1);
               ed.removeTypeCircle(name, k);
               return "remove circle " + std::to_string(k) + " of " + name;
             }
             case 2: {
               if (nc == 0) return std::string("edit circle: none");
               const int k = rng.below(nc);
               const int n = 1 + rng.below(4);
               for (int i = 0; i < n; ++i) {
                 const Circle c = ed.scene().types[static_cast<std::size_t>(typeIndexOf(ed.scene(), name))]
                                      .shape.circles[static_cast<std::size_t>(k)];
                 const double r = dragged(c.r, 0.01, 0, 0);
                 if (!(r > 0.0)) continue;  // the window only applies c[2] > 0
                 ed.setTypeCircle(name, k, Circle{{dragged(c.c.x, 0.01, 0, 0), dragged(c.c.y, 0.01, 0, 0)}, r},
                                  "circle");
               }
               ed.endMerge();
               return "drag circle " + std::to_string(k) + " of " + name;
             }
             case 3: {
               const int i = rng.below(nc + 1) - (rng.chance(0.1) ? 1 : 0), j = rng.below(nc + 1);
               ed.addTypeEdge(name, i, j);
               return "add edge " + std::to_string(i) + "-" + std::to_string(j) + " to " + name;
             }
             default: {
               const int k = rng.below(ne + 1);
               ed.removeTypeEdge(name, k);
               return "remove edge " + std::to_string(k) + " of " + name;
             }
           }
         }},
        {"draw-obstacle", 3,
         [&] {
           if (!editable()) return std::string("obstacle: blocked (running)");
           // Obstacle tool: clicks add vertices, right-click closes (fewer than 3: dropped).
           const Vec2 c = worldPoint(0.0);
           const int n = rng.below(7);
           Polygon p;
           for (int i = 0; i < n; ++i) {
             const double ang = rng.chance(0.8) ? 2 * M_PI * i / n + rng.in(-0.3, 0.3) : rng.in(0, 2 * M_PI);
             p.vertices.push_back(c + rng.in(0.5, 6.0) * Vec2{std::cos(ang), std::sin(ang)});
           }
           if (p.vertices.size() >= 3) ed.addObstacle(p);
           return "draw obstacle with " + std::to_string(n) + " clicks at " + fmt(c);
         }},
        {"edit-obstacle", 5,
         [&] {
           const int n = static_cast<int>(ed.scene().obstacles.size());
           if (n == 0) return std::string("edit obstacle: none");
           const int ob = rng.below(n);
           ed.selectObstacle(ob);
           const auto vs = ed.scene().obstacles[static_cast<std::size_t>(ob)].vertices;
           const int nv = static_cast<int>(vs.size());
           const int v = rng.below(nv);
           switch (rng.below(5)) {
             case 0: {
               const int k = 1 + rng.below(4);
               for (int i = 0; i < k; ++i)
                 ed.moveObstacleVertex(ob, v, {dragged(vs[static_cast<std::size_t>(v)].x, 0.05, 0, 0),
                                               dragged(vs[static_cast<std::size_t>(v)].y, 0.05, 0, 0)});
               ed.endMerge();
               return "drag vertex " + std::to_string(v) + " of obstacle " + std::to_string(ob);
             }
             case 1:
               ed.insertObstacleVertex(ob, v, 0.5 * (vs[static_cast<std::size_t>(v)] +
                                                     vs[static_cast<std::size_t>((v + 1) % nv)]));
               return "insert vertex after " + std::to_string(v) + " of obstacle " + std::to_string(ob);
             case 2:
               ed.removeObstacleVertex(ob, v);
               return "remove vertex " + std::to_string(v) + " of obstacle " + std::to_string(ob);
             case 3: {
               if (!editable()) return std::string("move obstacle: blocked (running)");
               const int k = 1 + rng.below(4);
               for (int i = 0; i < k; ++i) ed.moveObstacle(ob, {rng.in(-2, 2), rng.in(-2, 2)});
               ed.endMerge();
               return "drag obstacle " + std::to_string(ob);
             }
             default:
               ed.deleteObstacle(ob);
               return "delete obstacle " + std::to_string(ob);
           }
         }},
        {"scene-fields", 3,
         [&] {
           const Scene& s = ed.scene();
           switch (rng.below(4)) {
             case 0: {
               const std::string name = rng.chance(0.1) ? "" : "scene " + std::to_string(rng.below(100));
               ed.editScene("name", [&](Scene& sc) { sc.name = name; }, "name");
               ed.endMerge();
               return "name '" + name + "'";
             }
             case 1: {
               const double dur = typed(1.0, 120.0);
               if (dur > 0) ed.editScene("duration", [&](Scene& sc) { sc.duration = dur; }, "duration");
               ed.endMerge();
               return "duration " + fmt(dur);
             }
             case 2: {
               const int seed = rng.below(1000) - 5;
               if (seed >= 0)
                 ed.editScene("seed", [&](Scene& sc) { sc.seed = static_cast<std::uint64_t>(seed); }, "seed");
               ed.endMerge();
               return "scene seed " + std::to_string(seed);
             }
             default: {
               // The InputScalarN "bounds" field: one of four numbers typed.
               double b[4] = {s.bounds_min.x, s.bounds_min.y, s.bounds_max.x, s.bounds_max.y};
               const int k = rng.below(4);
               b[k] = rng.chance(0.7) ? b[k] + rng.in(-20, 20) : typed(-100, 100);
               ed.setBounds({b[0], b[1]}, {b[2], b[3]});
               ed.endMerge();
               return "bounds[" + std::to_string(k) + "] " + fmt(b[k]);
             }
           }
         }},
        {"param-slider", 10,
         [&] {
           // Every entry of the parameter table in turn (so each slider is moved), a random value.
           const auto& all = ParamTable::instance().all();
           const ParamSpec& spec = all[param_cursor++ % all.size()];
           params_touched.insert(spec.name);
           double v = sim.params().get(spec.name);
           const bool finite = std::isfinite(spec.min) && std::isfinite(spec.max) && spec.max - spec.min < 1e7;
           switch (spec.kind) {
             case ParamKind::Real:
               if (rng.chance(0.1)) v = typed(spec.min, finite ? spec.max : spec.min + 100);
               else if (finite) v = rng.chance(0.4) ? (rng.chance(0.5) ? spec.min : spec.max) : rng.in(spec.min, spec.max);
               else v = typed(-1e3, 1e3);
               break;
             case ParamKind::Int:
               v = spec.max - spec.min <= 1000 ? std::floor(rng.in(spec.min, spec.max + 1))
                                               : std::floor(typed(-1e3, 1e3));
               if (!std::isfinite(v)) v = 0;  // an int field cannot hold nan or inf
               v = std::clamp(v, -2147483648.0, 2147483647.0);
               break;
             case ParamKind::Bool: v = v != 0.0 ? 0.0 : 1.0; break;
             case ParamKind::Choice: v = rng.below(static_cast<int>(spec.choices.size())); break;
           }
           if (rng.chance(0.1)) v = spec.default_value;  // right-click: reset to default
           const std::string err = sim.setParam(spec.name, v);
           return "param " + spec.name + " = " + fmt(v) + (err.empty() ? "" : " (refused)");
         }},
        {"params-store-revert", 2,
         [&] {
           if (rng.chance(0.6)) {
             ed.setSceneParams(sim.params());  // "Store in scene"
             return std::string("store parameters in the scene");
           }
           sim.setParams(ed.scene().params);  // "Revert"
           return std::string("revert parameters");
         }},
        {"method", 2,
         [&] {
           const auto& all = MethodRegistry::instance().all();
           const std::string m = all[static_cast<std::size_t>(rng.below(static_cast<int>(all.size())))].name;
           sim.setMethod(m);
           return "method " + m;
         }},
        {"sim-seed", 1,
         [&] {
           const int s = rng.below(100);
           sim.setSeed(static_cast<std::uint64_t>(s));
           resetSim();
           return "simulation seed " + std::to_string(s);
         }},
        {"play", 4,
         [&] {
           playing = !playing;
           return std::string(playing ? "play" : "pause");
         }},
        {"step", 4,
         [&] {
           playing = false;
           const int n = 1 + rng.below(3);
           for (int i = 0; i < n; ++i) sim.step();
           return "step x" + std::to_string(n);
         }},
        {"reset", 2,
         [&] {
           resetSim();
           return std::string("reset");
         }},
        {"scrub", 3,
         [&] {
           const int n = static_cast<int>(sim.timeline().size());
           const int k = rng.below(n);
           playing = false;
           sim.scrub(k);
           return "scrub to frame " + std::to_string(k) + " of " + std::to_string(n);
         }},
        {"start-from-state", 1,
         [&] {
           if (!(sim.world().time() > 0.0 && sim.atLiveEnd())) return std::string("start from state: disabled");
           try {
             ed.startFromState(sim.world());
           } catch (const std::exception& e) {
             note = e.what();
           }
           return "start from t = " + fmt(sim.world().time());
         }},
        {"undo", 14,
         [&] {
           const int n = rng.chance(0.2) ? 1 + rng.below(10) : 1;
           int k = 0;
           for (int i = 0; i < n; ++i) k += ed.undo();
           return "undo x" + std::to_string(k);
         }},
        {"redo", 8,
         [&] {
           const int n = rng.chance(0.2) ? 1 + rng.below(10) : 1;
           int k = 0;
           for (int i = 0; i < n; ++i) k += ed.redo();
           return "redo x" + std::to_string(k);
         }},
        {"save", 3,
         [&] {
           // Save (current path) or Save As (one of a few names, or one of the opened copies).
           std::string target;
           if (ed.path().empty() || rng.chance(0.5))
             target = rng.chance(0.5) ? (dir / ("saved-" + std::to_string(rng.below(3)) + ".json")).string()
                                      : rng.pick(files);
           const std::string before = json(ed);
           const bool valid = ed.validate().empty();
           try {
             ed.save(target);
             if (!valid) FAIL("Save wrote a scene the loader rejects\n" << context());
             if (ed.dirty()) FAIL("dirty after a successful save\n" << context());
             if (std::find(files.begin(), files.end(), ed.path()) == files.end()) files.push_back(ed.path());
             ++saves_ok;
           } catch (const std::exception& e) {
             if (valid) FAIL("Save refused a valid scene: " << e.what() << "\n" << context());
             ++saves_refused;
           }
           if (json(ed) != before) FAIL("Save changed the scene\n" << context());
           return "save " + (target.empty() ? ed.path() : target);
         }},
        {"load", 2,
         [&] {
           // File > Open / New / New from generator, after the unsaved-changes dialog's Discard.
           const int k = rng.below(10);
           if (k == 0) {
             ed.newScene();
             documentChanged();
             return std::string("new scene");
           }
           if (k == 1) {
             GeneratorRequest req;
             const auto& fams = generatorFamilies();
             req.family = fams[static_cast<std::size_t>(rng.below(static_cast<int>(fams.size())))].name;
             req.seed = 1 + rng.below(50);
             req.agents = 2 + rng.below(10);
             try {
               ed.newFromGenerator(req);
               documentChanged();
             } catch (const InputErrors&) {
               return "generate " + req.family + ": refused";
             }
             return "generate " + req.family + " seed " + std::to_string(req.seed);
           }
           if (k == 2) {
             // A file that does not load: the document and its history stay.
             const fs::path bad = dir / "broken.json";
             const char* texts[] = {
                 "{\"schema_version\": 1, \"agents\": [", "{}",
                 // Valid for the loader, beyond the editor's limits (its contact check is float).
                 R"({"schema_version": 1, "name": "far", "bounds": {"min": [-1e40, -1e40], "max": [1e40, 1e40]},
                     "obstacles": [{"polygon": [[1e39, 0], [1.1e39, 0], [1.1e39, 1e38]]}], "agents": []})"};
             std::ofstream(bad) << texts[rng.below(3)];
             const std::string before = json(ed);
             const bool could_undo = ed.canUndo();
             try {
               ed.open(bad.string());
               FAIL("a broken file opened\n" << context());
             } catch (const InputErrors&) {
             }
             if (json(ed) != before || ed.canUndo() != could_undo)
               FAIL("a failed open changed the document\n" << context());
             return std::string("open a broken file");
           }
           const std::string f = rng.pick(files);
           try {
             ed.open(f);
           } catch (const InputErrors& e) {
             FAIL("a scene the editor saved or that is committed does not open: " << f << ": "
                                                                                  << e.what() << "\n" << context());
           }
           documentChanged();
           return "open " + fs::path(f).filename().string();
         }},
    };
  }

  /// The identities, on a copy of the editor (see the comment at the top).
  void check() {
    ++checks;
    const IdentityCheck c = checkIdentities(ed, baseline_scene, (dir / "check.json").string());
    if (!c.error.empty()) FAIL(c.error << "\n" << context());
    ++(c.saved ? check_saved : check_refused);
    if (sim.cursor() < 0 || sim.cursor() >= static_cast<int>(sim.timeline().size()))
      FAIL("timeline cursor out of range\n" << context());
  }

  void crashContext(const char* when) {
    std::snprintf(g_crash_context, sizeof g_crash_context, "seed %llu (AUTORVO_MONKEY_SEED), %s %s",
                  static_cast<unsigned long long>(seed), when, recent.back().c_str());
  }

  void run(int n) {
    defineActions();
    int total = 0;
    for (const Entry& e : actions) total += e.weight;
    for (index = 0; index < n; ++index) {
      recent.push_back(std::to_string(index) + " ...");
      if (recent.size() > 12) recent.pop_front();
      std::string desc;
      const char* name = "load (history full)";
      // History is bounded (Editor::kUndoLimit): past it undo-all cannot reach the loaded scene,
      // so reopen before that (the bound is tested on its own in test_editor_model.cpp).
      if (ed.undoDepth() + 12 >= Editor::kUndoLimit) {
        ed.open(files[static_cast<std::size_t>(rng.below(static_cast<int>(kScenes.size())))]);
        documentChanged();
        ++forced_loads;
        desc = "reopen: history nearly full";
      } else {
        int r = rng.below(total);
        std::size_t a = 0;
        while (r >= actions[a].weight) r -= actions[a++].weight;
        name = actions[a].name;
        recent.back() = std::to_string(index) + " " + name + " ...";
        crashContext("in action");
        desc = actions[a].run();
      }
      ++counts[name];
      recent.back() = std::to_string(index) + " " + desc;
      crashContext("after action");
      frame();
      check();
    }
  }
};

}  // namespace

TEST_CASE("gui monkey: random editor actions keep undo-all and save/load identities") {
  initialiseRegistry();
  const std::uint64_t seed = envNumber("AUTORVO_MONKEY_SEED", 20261224);
  const int n = static_cast<int>(envNumber("AUTORVO_MONKEY_ACTIONS", 2000));
  MESSAGE("monkey seed " << seed << ", " << n << " actions (AUTORVO_MONKEY_SEED, AUTORVO_MONKEY_ACTIONS)");
  const auto t0 = std::chrono::steady_clock::now();
  installCrashContext();
  Monkey m(seed);
  m.run(n);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ostringstream os;
  for (const auto& [k, c] : m.counts) os << " " << k << "=" << c;
  MESSAGE(n << " actions in " << std::lround(s * 10) / 10.0 << " s; saves " << m.saves_ok << " ok, " << m.saves_refused
            << " refused (invalid scene); per-action save + load " << m.check_saved << " written, "
            << m.check_refused << " refused; forced reloads " << m.forced_loads << "; parameter sliders moved "
            << m.params_touched.size() << " of " << ParamTable::instance().all().size() << ";" << os.str());
  CHECK(m.checks == n);
  // Every kind of action ran, and with enough actions every parameter slider was moved.
  for (const auto& e : m.actions) CHECK_MESSAGE(m.counts[e.name] > 0, e.name << " never ran");
  // The CI slice (2,000 actions) moves every slider: the parameter action takes them in turn.
  if (n >= 2000 || m.counts["param-slider"] >= static_cast<int>(ParamTable::instance().all().size()))
    CHECK(m.params_touched.size() == ParamTable::instance().all().size());
  // The save path itself ran, not only its refusals.
  CHECK(m.saves_ok > 0);
}
