#include "gui/app.hpp"

#define GLFW_INCLUDE_NONE
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <stb_image_write.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <map>
#include <sstream>

#include "autorvo/registry.hpp"
#include "engine/core/io.hpp"
#include "engine/core/kinematics.hpp"
#include "engine/render/renderer.hpp"
#include "gui/editor_model.hpp"
#include "gui/generator_form.hpp"
#include "gui/monkey_check.hpp"
#include "gui/run_export.hpp"
#include "gui/scene_view.hpp"
#include "gui/simulation.hpp"

namespace fs = std::filesystem;

namespace arvo::gui {

namespace {

constexpr double kDeg = 57.29577951308232;
constexpr float kLeftW = 300.f, kRightW = 380.f;

enum class Tool { Select, Agent, Obstacle };
enum class Drag { None, Pan, Move, Goal, Heading, Box, Place, Vertex, MoveObstacle };
enum class Pending { None, New, Open, Quit, Generate };

struct App {
  AppOptions opt;
  GLFWwindow* window = nullptr;
  render::Renderer renderer;
  Editor editor;
  Simulation sim;
  std::uint64_t sim_revision = ~0ull;
  ViewOptions view;
  render::RenderScene rs;
  // Camera (world point at the viewport centre, scale).
  Vec2 cam_centre;
  double ppm = 10.0;
  int fb_w = 1280, fb_h = 800;
  float menu_h = 20.f;
  // Interaction.
  Tool tool = Tool::Select;
  std::string place_type = "car";
  Drag drag = Drag::None;
  Vec2 drag_start_world, drag_last_world;
  ImVec2 drag_start_px;
  int drag_vertex = -1;
  std::vector<Vec2> pending_polygon;
  // Simulation.
  bool playing = false;
  float speed = 1.f;
  double sim_accum = 0.0;
  // Inspector cache.
  Inspection inspection;
  std::uint64_t inspect_key = ~0ull;
  // Dialogs.
  Pending pending = Pending::None;
  bool open_unsaved_popup = false, open_open_popup = false, open_saveas_popup = false;
  bool open_generator_popup = false;
  GeneratorForm gen_form;          // File > New from generator
  GeneratorRequest gen_request;    // what Generate asked for (runs once unsaved changes are settled)
  std::string gen_error;
  std::string path_buffer;
  std::string pending_open_path;
  bool quit_after_save = false;
  std::string status;
  double status_time = 0.0;
  // File > Export run (gui/run_export.hpp): replayed and written on a worker thread, so a long
  // run does not freeze the window; the result comes back as a status note (errors also in the
  // dialog, opened again). The atomics are declared before the future: it is destroyed first.
  bool open_export_popup = false;
  std::string export_dir;          // the dialog's folder
  std::string export_default;      // the default it was last set to (followed until edited)
  bool export_compress = false;
  std::string export_error;        // why the last export failed
  std::atomic<std::uint64_t> export_done{0}, export_total{0};
  std::atomic<bool> export_cancel{false};
  std::future<RunExportResult> export_job;
  bool screenshot_requested = false;
  std::string screenshot_path;
  int screenshot_counter = 0;
  bool should_quit = false;
  bool show_types = false;
  std::string type_sel = "car";
  std::string param_filter;
  int frame_no = 0;
  std::map<std::string, std::array<float, 4>> layout;
  // --monkey (see AppOptions::monkey).
  struct MonkeyInput {
    ImVec2 pos;
    bool down[3] = {false, false, false};
    bool ctrl = false, shift = false;
    int key = -1;  // GLFW key held for this frame
    float wheel = 0.f;
    std::string chars;
  };
  std::deque<MonkeyInput> monkey_queue;
  std::uint64_t monkey_state = 0;
  int monkey_done = 0, monkey_saved = 0, monkey_refused = 0, monkey_quits = 0, monkey_edits = 0;
  std::uint64_t monkey_revision = 0;
  int monkey_last_key = -1;
  bool monkey_failed = false, monkey_finished = false;
  bool modal_open = false;  // a modal dialog was drawn this frame
  int monkey_modal = 0;     // actions planned while one was open
  int monkey_reopens = 0;
  std::string monkey_reopen;  // the scene the monkey reopens when the history fills up
  std::string monkey_action;
  Scene monkey_loaded;  // the scene as last opened: undo all must give it back
  std::map<std::string, std::array<float, 4>> monkey_layout;  // the last frame's widgets
  std::chrono::steady_clock::time_point monkey_t0;

  // ---- helpers ----
  void note(const std::string& s) {
    status = s;
    status_time = glfwGetTime();
    std::fprintf(stderr, "autorvo-gui: %s\n", s.c_str());
  }
  void rect(const std::string& name) {
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    layout[name] = {a.x, a.y, b.x, b.y};
  }
  Vec2 toWorld(ImVec2 px) const {
    return {cam_centre.x + (px.x - 0.5 * fb_w) / ppm, cam_centre.y - (px.y - 0.5 * fb_h) / ppm};
  }
  ImVec2 toPx(Vec2 w) const {
    return {static_cast<float>(0.5 * fb_w + (w.x - cam_centre.x) * ppm),
            static_cast<float>(0.5 * fb_h - (w.y - cam_centre.y) * ppm)};
  }
  bool editable() const { return sim.world().stepCount() == 0 && sim.atLiveEnd(); }
  AgentId singleSelection() const {
    return editor.selectedAgents().size() == 1 ? *editor.selectedAgents().begin() : -1;
  }

  void fitView(const render::ViewRect& v) {
    const double usable_w = std::max(50.0, fb_w - kLeftW - kRightW - 20.0);
    const double usable_h = std::max(50.0, fb_h - menu_h - 70.0);
    ppm = std::min(usable_w / std::max(v.width(), 1e-3), usable_h / std::max(v.height(), 1e-3));
    // Centre the view in the free area between the panels.
    const double free_cx = kLeftW + 0.5 * (fb_w - kLeftW - kRightW);
    const double free_cy = menu_h + 0.5 * (fb_h - menu_h - 50.0);
    const Vec2 vc{0.5 * (v.min.x + v.max.x), 0.5 * (v.min.y + v.max.y)};
    cam_centre = {vc.x - (free_cx - 0.5 * fb_w) / ppm, vc.y + (free_cy - 0.5 * fb_h) / ppm};
  }
  void fitScene() {
    const render::ViewRect bounds{editor.scene().bounds_min, editor.scene().bounds_max};
    if (editor.scene().agents.empty()) fitView(bounds);
    else fitView(render::fitAgentsAndGoals(sim.world(), bounds));
  }

  void resetSim() {
    try {
      sim.reset(editor.scene());
    } catch (const std::exception& e) {
      note(std::string("cannot build the world: ") + e.what());
    }
    sim_revision = editor.revision();
    playing = false;
    inspect_key = ~0ull;
  }
  void documentChanged() {
    try {
      sim.load(editor.scene());
    } catch (const std::exception& e) {
      note(std::string("cannot build the world: ") + e.what());
    }
    sim_revision = editor.revision();
    playing = false;
    inspect_key = ~0ull;
    fitScene();
    monkey_loaded = editor.scene();
  }

  void openScene(const std::string& path) {
    try {
      editor.open(path);
      documentChanged();
      note("opened " + path);
    } catch (const InputErrors& e) {
      std::string msg = "cannot open " + path + ":";
      for (const InputError& err : e.errors()) msg += "\n  " + err.format();
      note(msg);
    } catch (const std::exception& e) {
      note("cannot open " + path + ": " + e.what());
    }
  }
  bool saveTo(const std::string& path) {
    try {
      editor.save(path);
      note("saved " + editor.path());
      return true;
    } catch (const std::exception& e) {
      note(std::string("save failed: ") + e.what());
      return false;
    }
  }
  void save() {
    if (editor.path().empty()) {
      path_buffer = "untitled.json";
      open_saveas_popup = true;
    } else {
      saveTo("");
    }
  }
  /// Edit > Start from the simulated state (Editor::startFromState).
  void takeSimulatedState() {
    try {
      editor.startFromState(sim.world());
      note("the scene now starts from the simulated state (untitled: Save asks for a file); Undo goes back");
    } catch (const std::exception& e) {
      note(std::string("cannot take the simulated state: ") + e.what());
    }
  }

  /// Runs an action that would lose unsaved changes, after asking.
  void guarded(Pending what) {
    if (editor.dirty()) {
      pending = what;
      open_unsaved_popup = true;
    } else {
      perform(what);
    }
  }
  void generateDocument() {
    try {
      editor.newFromGenerator(gen_request);
      gen_error.clear();
      documentChanged();
      note("generated " + editor.scene().name + " (untitled: Save asks for a file); " +
           generatorCommand(gen_request));
    } catch (const InputErrors& e) {
      gen_error.clear();
      for (const InputError& err : e.errors()) gen_error += err.format() + "\n";
      open_generator_popup = true;  // back to the dialog, which shows what is wrong
    } catch (const std::exception& e) {
      gen_error = e.what();
      open_generator_popup = true;
    }
  }
  void perform(Pending what) {
    if (what == Pending::Generate) {
      generateDocument();
    } else if (what == Pending::New) {
      editor.newScene();
      documentChanged();
    } else if (what == Pending::Open) {
      if (!pending_open_path.empty()) openScene(pending_open_path);
      else open_open_popup = true;
    } else if (what == Pending::Quit) {
      should_quit = true;
    }
    pending = Pending::None;
  }
  void requestScreenshot(const std::string& path = "") {
    screenshot_requested = true;
    if (!path.empty()) screenshot_path = path;
    else if (!opt.screenshot.empty()) screenshot_path = opt.screenshot;
    else {
      char name[64];
      std::snprintf(name, sizeof name, "autorvo-gui-%03d.png", screenshot_counter++);
      screenshot_path = name;
    }
  }
  void writeScreenshot() {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(fb_w) * fb_h * 4);
    glReadBuffer(GL_BACK);  // before the swap (build-stack.md P8)
    render::Renderer::readPixelsRgba(fb_w, fb_h, rgba.data());
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(fb_w) * fb_h * 3);
    for (std::size_t i = 0, n = static_cast<std::size_t>(fb_w) * fb_h; i < n; ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = rgba[i * 4 + c];
    stbi_flip_vertically_on_write(1);
    std::string data;
    auto sink = [](void* ctx, void* d, int size) {
      static_cast<std::string*>(ctx)->append(static_cast<const char*>(d), static_cast<std::size_t>(size));
    };
    if (!stbi_write_png_to_func(sink, &data, fb_w, fb_h, 3, rgb.data(), fb_w * 3)) {
      note("screenshot: PNG encoding failed");
      return;
    }
    try {
      writeFileAtomic(screenshot_path, data);
      note("screenshot " + screenshot_path);
    } catch (const std::exception& e) {
      note(std::string("screenshot failed: ") + e.what());
    }
  }
  void writeLayout() {
    if (opt.layout.empty()) return;
    std::ostringstream os;
    os.precision(10);
    os << "{\n \"frame\": " << frame_no << ",\n \"width\": " << fb_w << ", \"height\": " << fb_h
       << ",\n \"camera\": {\"centre\": [" << cam_centre.x << ", " << cam_centre.y
       << "], \"pixels_per_metre\": " << ppm << "},\n \"dirty\": " << (editor.dirty() ? "true" : "false")
       << ",\n \"step\": " << sim.world().stepCount() << ",\n \"agents\": " << editor.scene().agents.size()
       << ",\n \"widgets\": {";
    bool first = true;
    for (const auto& [k, r] : layout) {
      os << (first ? "\n" : ",\n") << "  \"" << k << "\": [" << r[0] << ", " << r[1] << ", " << r[2]
         << ", " << r[3] << "]";
      first = false;
    }
    os << "\n }\n}\n";
    try {
      writeFileAtomic(opt.layout, os.str());
    } catch (...) {
    }
  }

  // ---- --monkey: random input through ImGui's IO, so every widget and shortcut handler runs ----
  std::uint64_t monkeyNext() {
    std::uint64_t z = (monkey_state += 0x9E3779B97F4A7C15ull);  // splitmix64
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float monkeyU() { return static_cast<float>(monkeyNext() >> 40) * (1.f / 16777216.f); }
  int monkeyBelow(int n) { return n <= 0 ? 0 : static_cast<int>(monkeyNext() % static_cast<std::uint64_t>(n)); }
  ImVec2 monkeyPoint() { return ImVec2(monkeyU() * fb_w, monkeyU() * fb_h); }
  ImVec2 monkeyWidget() {
    // Any widget of the last frame but Quit (a quit would end the run) and Shot (a 4 MB PNG).
    std::vector<std::array<float, 4>> rects;
    for (const auto& [k, r] : monkey_layout)
      if (k != "button:quit" && k != "button:screenshot") rects.push_back(r);
    if (rects.empty()) return monkeyPoint();
    const auto& r = rects[static_cast<std::size_t>(monkeyBelow(static_cast<int>(rects.size())))];
    return ImVec2(r[0] + monkeyU() * (r[2] - r[0]), r[1] + monkeyU() * (r[3] - r[1]));
  }
  ImVec2 monkeyAgentPoint() {
    const auto& agents = editor.scene().agents;
    if (agents.empty()) return monkeyPoint();
    const AgentDef& a = agents[static_cast<std::size_t>(monkeyBelow(static_cast<int>(agents.size())))];
    ImVec2 gp, hp;
    if (singleSelection() == a.id && handles(gp, hp) && monkeyU() < 0.5f) return monkeyU() < 0.5f ? gp : hp;
    return toPx(a.position);
  }
  void monkeyClick(ImVec2 p, int button = 0, bool ctrl = false, bool shift = false) {
    MonkeyInput in;
    in.pos = p;
    in.ctrl = ctrl;
    in.shift = shift;
    monkey_queue.push_back(in);
    in.down[button] = true;
    monkey_queue.push_back(in);
    in.down[button] = false;
    monkey_queue.push_back(in);
  }
  void monkeyDrag(ImVec2 a, ImVec2 b, int button, bool ctrl) {
    MonkeyInput in;
    in.pos = a;
    in.ctrl = ctrl;
    monkey_queue.push_back(in);
    in.down[button] = true;
    const int n = 2 + monkeyBelow(5);
    for (int k = 0; k <= n; ++k) {
      in.pos = ImVec2(a.x + (b.x - a.x) * k / n, a.y + (b.y - a.y) * k / n);
      monkey_queue.push_back(in);
    }
    in.down[button] = false;
    monkey_queue.push_back(in);
  }
  void monkeyKey(int key, bool ctrl, bool shift) {
    MonkeyInput in;
    in.pos = ImGui::GetIO().MousePos;
    in.ctrl = ctrl;
    in.shift = shift;
    monkey_queue.push_back(in);
    in.key = key;
    monkey_queue.push_back(in);
    in.key = -1;
    monkey_queue.push_back(in);
  }
  void monkeyPlan() {
    static const char* const typed[] = {"0", "-0", "1", "2.5", "-3", "45", "180", "1e9", "1e300",
                                        "-1e300", "nan", "inf", "-inf", "0.001", "99999", "abc"};
    static const int keys[] = {GLFW_KEY_Z, GLFW_KEY_Y, GLFW_KEY_S, GLFW_KEY_D, GLFW_KEY_A,
                               GLFW_KEY_O, GLFW_KEY_N, GLFW_KEY_DELETE, GLFW_KEY_SPACE,
                               GLFW_KEY_PERIOD, GLFW_KEY_RIGHT, GLFW_KEY_R, GLFW_KEY_F,
                               GLFW_KEY_ENTER, GLFW_KEY_ESCAPE, GLFW_KEY_TAB, GLFW_KEY_BACKSPACE};
    char what[160];
    if (editor.undoDepth() + 12 >= Editor::kUndoLimit) {
      // Past the history's bound undo all cannot reach the opened scene: reopen it first (File >
      // Open, called directly).
      try {
        editor.open(monkey_reopen);
      } catch (const std::exception&) {
        editor.newScene();
      }
      documentChanged();
      ++monkey_reopens;
      monkey_queue.push_back(MonkeyInput{});
      monkey_action = "reopen " + monkey_reopen + " (history nearly full)";
      return;
    }
    if (editor.scene().agents.size() > 80) {
      monkeyKey(GLFW_KEY_Z, true, false);  // keeps frames and checks fast: Ctrl+D doubles the scene
      monkey_action = "key Ctrl+Z (over 80 agents)";
      return;
    }
    if (!editable() && monkeyU() < 0.3f) {
      monkeyKey(GLFW_KEY_R, false, false);  // as a user would: Reset, to edit at t = 0
      monkey_action = "key R (reset)";
      return;
    }
    if (modal_open) {
      ++monkey_modal;
      std::vector<std::string> buttons;
      for (const auto& [name, r] : monkey_layout)
        if (name.rfind("popup:", 0) == 0 || name.rfind("gen:", 0) == 0) buttons.push_back(name);
      if (!buttons.empty() && monkeyU() < 0.5f) {
        const std::string& b = buttons[static_cast<std::size_t>(monkeyBelow(static_cast<int>(buttons.size())))];
        const auto& r = monkey_layout[b];
        monkeyClick(ImVec2(0.5f * (r[0] + r[2]), 0.5f * (r[1] + r[3])));
        monkey_action = "dialog: click " + b;
        return;
      }
    }
    const int k = monkeyBelow(100);
    if (k < 22) {
      const ImVec2 p = monkeyWidget();
      monkeyClick(p);
      std::snprintf(what, sizeof what, "click widget at (%.0f, %.0f)", p.x, p.y);
    } else if (k < 34) {
      const ImVec2 p = monkeyPoint();
      monkeyClick(p, monkeyU() < 0.85f ? 0 : 1, false, monkeyU() < 0.15f);
      std::snprintf(what, sizeof what, "click at (%.0f, %.0f)", p.x, p.y);
    } else if (k < 50) {
      const ImVec2 a = monkeyAgentPoint();
      const ImVec2 b(a.x + (monkeyU() - 0.5f) * 200.f, a.y + (monkeyU() - 0.5f) * 200.f);
      monkeyDrag(a, b, 0, monkeyU() < 0.2f);
      std::snprintf(what, sizeof what, "drag from agent/handle (%.0f, %.0f) to (%.0f, %.0f)", a.x, a.y, b.x, b.y);
    } else if (k < 62) {
      // Sliders and drag fields: press on a widget and move sideways.
      const ImVec2 a = monkeyU() < 0.6f ? monkeyWidget() : monkeyPoint();
      const ImVec2 b(a.x + (monkeyU() - 0.5f) * 400.f, a.y + (monkeyU() - 0.5f) * 40.f);
      monkeyDrag(a, b, monkeyU() < 0.9f ? 0 : 1, false);
      std::snprintf(what, sizeof what, "drag (%.0f, %.0f) to (%.0f, %.0f)", a.x, a.y, b.x, b.y);
    } else if (k < 72) {
      const ImVec2 p = monkeyU() < 0.5f ? monkeyWidget() : monkeyPoint();
      const char* text = typed[monkeyBelow(static_cast<int>(sizeof typed / sizeof *typed))];
      monkeyClick(p, 0, true);  // Ctrl+click: a slider or drag becomes a text field
      MonkeyInput in;
      in.pos = p;
      in.key = GLFW_KEY_A;  // select what is there
      in.ctrl = true;
      monkey_queue.push_back(in);
      in = MonkeyInput{};
      in.pos = p;
      in.chars = text;
      monkey_queue.push_back(in);
      in.chars.clear();
      in.key = GLFW_KEY_ENTER;
      monkey_queue.push_back(in);
      in.key = -1;
      monkey_queue.push_back(in);
      std::snprintf(what, sizeof what, "type '%s' into (%.0f, %.0f)", text, p.x, p.y);
    } else if (k < 78) {
      // A menu of the menu bar (File, Edit, View), then a point under it (an item, or outside).
      const ImVec2 m(10.f + monkeyU() * 110.f, 0.5f * menu_h);
      monkeyClick(m);
      const ImVec2 item(m.x + (monkeyU() - 0.3f) * 120.f, menu_h + monkeyU() * 230.f);
      monkeyClick(item);
      std::snprintf(what, sizeof what, "menu at x %.0f, then (%.0f, %.0f)", m.x, item.x, item.y);
    } else if (k < 92) {
      // Undo is a third of the keys: the monkey must also walk back to scenes that can be saved.
      const bool undo = monkeyU() < 0.33f;
      const int key = undo ? GLFW_KEY_Z : keys[monkeyBelow(static_cast<int>(sizeof keys / sizeof *keys))];
      const bool ctrl = undo || monkeyU() < 0.5f, shift = !undo && monkeyU() < 0.2f;
      monkeyKey(key, ctrl, shift);
      std::snprintf(what, sizeof what, "key %d%s%s", key, ctrl ? " +ctrl" : "", shift ? " +shift" : "");
    } else {
      MonkeyInput in;
      in.pos = monkeyPoint();
      in.wheel = (monkeyU() - 0.5f) * 6.f;
      monkey_queue.push_back(in);
      std::snprintf(what, sizeof what, "wheel %.1f at (%.0f, %.0f)", in.wheel, in.pos.x, in.pos.y);
    }
    monkey_action = what;
  }
  /// Called between the backend's NewFrame and ImGui::NewFrame: checks the last action once its
  /// frames are done, plans the next, and writes this frame's input over the (idle) real input.
  void monkeyFrame() {
    ImGuiIO& io = ImGui::GetIO();
    if (monkey_queue.empty()) {
      if (monkey_done > 0) {
        const fs::path scratch = fs::temp_directory_path() /
                                 ("autorvo-gui-monkey-" + std::to_string(::getpid()) + ".json");
        const IdentityCheck c = checkIdentities(editor, monkey_loaded, scratch.string());
        std::error_code ec;
        fs::remove(scratch, ec);
        ++(c.saved ? monkey_saved : monkey_refused);
        monkey_edits += editor.revision() != monkey_revision;
        if (!c.error.empty()) {
          std::fprintf(stderr, "autorvo-gui --monkey: FAILED at seed %llu, action %d (%s): %s\n",
                       static_cast<unsigned long long>(opt.monkey_seed), monkey_done - 1,
                       monkey_action.c_str(), c.error.c_str());
          monkey_failed = monkey_finished = should_quit = true;
          return;
        }
      }
      if (monkey_done == opt.monkey) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - monkey_t0).count();
        std::fprintf(stderr, "autorvo-gui --monkey: %d actions, seed %llu, %.1f s, %d frames, %d "
                     "actions changed the document; identities hold after every action (save + "
                     "open checked %d times, refused %d: invalid scene); %d actions with a dialog "
                     "open; quit requests ignored %d; reopened with a full history %d\n",
                     monkey_done, static_cast<unsigned long long>(opt.monkey_seed), s, frame_no,
                     monkey_edits, monkey_saved, monkey_refused, monkey_modal, monkey_quits, monkey_reopens);
        monkey_finished = should_quit = true;
        return;
      }
      if (monkey_done > 0 && monkey_done % 100 == 0)
        std::fprintf(stderr, "autorvo-gui --monkey: %d of %d actions, %.1f s, %zu agents\n", monkey_done,
                     opt.monkey, std::chrono::duration<double>(std::chrono::steady_clock::now() - monkey_t0).count(),
                     editor.scene().agents.size());
      monkeyPlan();
      ++monkey_done;
      monkey_revision = editor.revision();
    }
    const MonkeyInput in = monkey_queue.front();
    monkey_queue.pop_front();
    io.MousePos = in.pos;
    for (int b = 0; b < 3; ++b) io.MouseDown[b] = in.down[b];
    io.MouseWheel = in.wheel;
    io.KeyCtrl = in.ctrl;
    io.KeyShift = in.shift;
    io.KeysDown[GLFW_KEY_LEFT_CONTROL] = in.ctrl;
    io.KeysDown[GLFW_KEY_LEFT_SHIFT] = in.shift;
    if (monkey_last_key >= 0) io.KeysDown[monkey_last_key] = false;
    if (in.key >= 0) io.KeysDown[in.key] = true;
    monkey_last_key = in.key;
    for (char c : in.chars) io.AddInputCharacter(static_cast<unsigned char>(c));
  }

  // ---- per-frame parts ----
  void syncSimulation() {
    if (editor.revision() != sim_revision) resetSim();
    if (!playing) return;
    if (opt.steps_per_frame > 0) {
      sim.run(opt.steps_per_frame);
      return;
    }
    sim_accum += ImGui::GetIO().DeltaTime * speed;
    const double dt = sim.world().config().dt;
    int n = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (sim_accum >= dt && n < 200) {
      sim.step();
      sim_accum -= dt;
      ++n;
      // Never stall the UI: give up real time when the scene is too heavy.
      if (std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(60)) {
        sim_accum = 0.0;
        break;
      }
    }
  }

  void updateInspection() {
    const AgentId id = singleSelection();
    const std::uint64_t key = (sim.world().stepCount() * 1000003ull) ^
                              (static_cast<std::uint64_t>(id + 1) * 7919ull) ^
                              std::hash<std::string>()(sim.method() + sim.cliCommand(""));
    if (key == inspect_key) return;
    inspect_key = key;
    inspection = Inspection{};
    if (id >= 0 && sim.atLiveEnd()) sim.inspect(id, inspection);
  }

  void shortcuts() {
    ImGuiIO& io = ImGui::GetIO();
    if (io.WantTextInput) return;
    const bool ctrl = io.KeyCtrl, shift = io.KeyShift;
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) {
      if (shift) editor.redo();
      else editor.undo();
    }
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false)) editor.redo();
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) {
      if (shift) {
        path_buffer = editor.path().empty() ? "untitled.json" : editor.path();
        open_saveas_popup = true;
      } else {
        save();
      }
    }
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) {
      pending_open_path.clear();
      guarded(Pending::Open);
    }
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_N, false)) guarded(Pending::New);
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) guarded(Pending::Quit);
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_D, false)) editor.duplicateSelected();
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_A, false)) editor.selectAll();
    if (io.WantCaptureKeyboard) return;
    if (!ctrl && ImGui::IsKeyPressed(GLFW_KEY_DELETE, false)) editor.deleteSelected();
    if (!ctrl && ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) playing = !playing;
    if (!ctrl && (ImGui::IsKeyPressed(GLFW_KEY_PERIOD) || ImGui::IsKeyPressed(GLFW_KEY_RIGHT))) {
      playing = false;
      sim.step();
    }
    if (!ctrl && ImGui::IsKeyPressed(GLFW_KEY_R, false)) resetSim();
    if (!ctrl && ImGui::IsKeyPressed(GLFW_KEY_F, false)) fitScene();
    if (!ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) tool = Tool::Select;
    if (!ctrl && ImGui::IsKeyPressed(GLFW_KEY_A, false)) tool = Tool::Agent;
    if (!ctrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) tool = Tool::Obstacle;
    if (ImGui::IsKeyPressed(GLFW_KEY_F12, false)) requestScreenshot();
    if (tool == Tool::Obstacle) {
      if (ImGui::IsKeyPressed(GLFW_KEY_ENTER, false)) closePolygon();
      if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) pending_polygon.clear();
    }
  }

  void closePolygon() {
    if (pending_polygon.size() >= 3) {
      Polygon p;
      p.vertices = pending_polygon;
      editor.addObstacle(p);
    }
    pending_polygon.clear();
  }

  // Handles of the single selected agent (pixel positions).
  bool handles(ImVec2& goal_px, ImVec2& heading_px) const {
    const AgentDef* a = editor.findAgent(singleSelection());
    if (!a || !editable()) return false;
    const int ti = typeIndexOf(editor.scene(), a->type);
    const double len = ti >= 0 ? editor.scene().types[static_cast<std::size_t>(ti)].length() : 2.0;
    goal_px = toPx(a->goal);
    heading_px = toPx(a->position + (0.5 * len + 1.0) * Vec2{std::cos(a->heading), std::sin(a->heading)});
    return true;
  }

  void viewportInput() {
    ImGuiIO& io = ImGui::GetIO();
    const ImVec2 mp = io.MousePos;
    const Vec2 w = toWorld(mp);
    if (!io.WantCaptureMouse) {
      if (io.MouseWheel != 0.f) {
        const double f = std::pow(1.15, io.MouseWheel);
        const Vec2 before = w;
        ppm = std::clamp(ppm * f, 0.2, 2000.0);
        const Vec2 after = toWorld(mp);
        cam_centre = cam_centre + (before - after);
      }
      if (ImGui::IsMouseClicked(ImGuiMouseButton_Middle) ||
          (ImGui::IsMouseClicked(ImGuiMouseButton_Right) && tool != Tool::Obstacle)) {
        drag = Drag::Pan;
        drag_start_px = mp;
      }
      if (tool == Tool::Obstacle && ImGui::IsMouseClicked(ImGuiMouseButton_Right)) closePolygon();
      if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) beginLeft(w, mp);
    }
    if (drag == Drag::Pan) {
      const ImVec2 d = io.MouseDelta;
      cam_centre = cam_centre + Vec2{-d.x / ppm, d.y / ppm};
      if (!ImGui::IsMouseDown(ImGuiMouseButton_Middle) && !ImGui::IsMouseDown(ImGuiMouseButton_Right))
        drag = Drag::None;
      return;
    }
    if (drag == Drag::None) return;
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      dragLeft(w);
    } else {
      endLeft(w, mp);
    }
    drag_last_world = w;
  }

  void beginLeft(Vec2 w, ImVec2 mp) {
    drag_start_world = drag_last_world = w;
    drag_start_px = mp;
    const double pick = 6.0 / ppm;
    if (tool == Tool::Agent) {
      if (editable()) drag = Drag::Place;
      else note("press Reset (R) to edit: editing happens at t = 0");
      return;
    }
    if (tool == Tool::Obstacle) {
      if (!editable()) return note("press Reset (R) to edit: editing happens at t = 0");
      pending_polygon.push_back(w);
      return;
    }
    ImVec2 gp, hp;
    auto near = [&](ImVec2 a) { return std::hypot(a.x - mp.x, a.y - mp.y) <= 9.0; };
    if (handles(gp, hp)) {
      if (near(gp)) return void(drag = Drag::Goal);
      if (near(hp)) return void(drag = Drag::Heading);
    }
    const int so = editor.selectedObstacle();
    if (so >= 0 && editable()) {
      const auto& vs = editor.scene().obstacles[static_cast<std::size_t>(so)].vertices;
      for (std::size_t i = 0; i < vs.size(); ++i)
        if (near(toPx(vs[i]))) {
          drag_vertex = static_cast<int>(i);
          return void(drag = Drag::Vertex);
        }
    }
    const bool additive = ImGui::GetIO().KeyShift;
    if (!editable()) {
      // Running: pick by the shown positions, for the inspector.
      AgentId hit = -1;
      for (const Agent& a : sim.shown().agents) {
        const AgentType& t = sim.world().types()[a.type_index];
        if (norm(footprintCentreOf(t, a.state) - w) <= std::max(0.5 * t.length(), 0.4)) hit = a.id;
      }
      if (hit >= 0) editor.selectAgent(hit, additive);
      else if (!additive) editor.clearSelection();
      return;
    }
    const AgentId id = editor.agentAt(w, pick);
    if (id >= 0) {
      if (!editor.selectedAgents().count(id)) editor.selectAgent(id, additive);
      drag = Drag::Move;
      return;
    }
    const int ob = editor.obstacleAt(w, pick);
    if (ob >= 0) {
      editor.selectObstacle(ob);
      drag = Drag::MoveObstacle;
      return;
    }
    drag = Drag::Box;
  }

  void dragLeft(Vec2 w) {
    const Vec2 d = w - drag_last_world;
    switch (drag) {
      case Drag::Move:
        if (norm(d) > 0) editor.moveSelected(d, ImGui::GetIO().KeyCtrl);
        break;
      case Drag::Goal: editor.setGoal(singleSelection(), w); break;
      case Drag::Heading: {
        const AgentDef* a = editor.findAgent(singleSelection());
        if (a && norm(w - a->position) > 1e-6)
          editor.setHeading(a->id, std::atan2(w.y - a->position.y, w.x - a->position.x));
        break;
      }
      case Drag::Vertex: editor.moveObstacleVertex(editor.selectedObstacle(), drag_vertex, w); break;
      case Drag::MoveObstacle:
        if (norm(d) > 0) editor.moveObstacle(editor.selectedObstacle(), d);
        break;
      default: break;
    }
  }

  void endLeft(Vec2 w, ImVec2 mp) {
    const double moved_px = std::hypot(mp.x - drag_start_px.x, mp.y - drag_start_px.y);
    if (drag == Drag::Place) {
      const Vec2 d = w - drag_start_world;
      const double heading = moved_px > 6.0 ? std::atan2(d.y, d.x) : 0.0;
      try {
        editor.addAgent(place_type, drag_start_world, heading);
      } catch (const std::exception& e) {
        note(e.what());
      }
    } else if (drag == Drag::Box) {
      if (moved_px > 4.0) editor.selectBox(drag_start_world, w, ImGui::GetIO().KeyShift);
      else editor.selectAt(w, ImGui::GetIO().KeyShift, 6.0 / ppm);
    }
    editor.endMerge();
    drag = Drag::None;
  }

  void drawViewportDecorations() {
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    const ImU32 handle = IM_COL32(255, 140, 0, 255), dark = IM_COL32(40, 40, 40, 255);
    ImVec2 gp, hp;
    if (handles(gp, hp)) {
      const AgentDef* a = editor.findAgent(singleSelection());
      const ImVec2 ap = toPx(a->position);
      dl->AddLine(ap, gp, IM_COL32(200, 30, 30, 160), 1.5f);
      dl->AddCircleFilled(gp, 7.f, IM_COL32(220, 40, 40, 255));
      dl->AddCircle(gp, 7.f, dark, 0, 1.5f);
      dl->AddLine(ap, hp, handle, 2.f);
      dl->AddCircleFilled(hp, 6.f, handle);
      dl->AddCircle(hp, 6.f, dark, 0, 1.5f);
    }
    const int so = editor.selectedObstacle();
    if (so >= 0 && so < static_cast<int>(editor.scene().obstacles.size())) {
      const auto& vs = editor.scene().obstacles[static_cast<std::size_t>(so)].vertices;
      for (std::size_t i = 0; i < vs.size(); ++i) {
        dl->AddLine(toPx(vs[i]), toPx(vs[(i + 1) % vs.size()]), handle, 2.f);
        dl->AddRectFilled(ImVec2(toPx(vs[i]).x - 4, toPx(vs[i]).y - 4),
                          ImVec2(toPx(vs[i]).x + 4, toPx(vs[i]).y + 4), handle);
      }
    }
    if (!pending_polygon.empty()) {
      for (std::size_t i = 0; i + 1 < pending_polygon.size(); ++i)
        dl->AddLine(toPx(pending_polygon[i]), toPx(pending_polygon[i + 1]), dark, 2.f);
      dl->AddLine(toPx(pending_polygon.back()), ImGui::GetIO().MousePos, IM_COL32(40, 40, 40, 120), 1.f);
      for (const Vec2& v : pending_polygon) dl->AddCircleFilled(toPx(v), 4.f, dark);
    }
    if (drag == Drag::Box) {
      const ImVec2 a = toPx(drag_start_world), b = ImGui::GetIO().MousePos;
      dl->AddRectFilled(a, b, IM_COL32(60, 120, 255, 40));
      dl->AddRect(a, b, IM_COL32(60, 120, 255, 200));
    }
    if (drag == Drag::Place) {
      dl->AddLine(toPx(drag_start_world), ImGui::GetIO().MousePos, handle, 2.f);
    }
  }

  // ---- panels ----
  void menuBar() {
    if (!ImGui::BeginMainMenuBar()) return;
    menu_h = ImGui::GetWindowSize().y;
    const bool file_menu = ImGui::BeginMenu("File");
    rect("menu:file");
    if (file_menu) {
      if (ImGui::MenuItem("New", "Ctrl+N")) guarded(Pending::New);
      if (ImGui::MenuItem("New from generator...")) open_generator_popup = true;
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("a randomised, valid scene of one of the generator's families "
                          "(autorvo generate; docs/generator.md)");
      if (ImGui::MenuItem("Open...", "Ctrl+O")) {
        pending_open_path.clear();
        guarded(Pending::Open);
      }
      if (ImGui::MenuItem("Save", "Ctrl+S")) save();
      if (ImGui::MenuItem("Save As...", "Ctrl+Shift+S")) {
        path_buffer = editor.path().empty() ? "untitled.json" : editor.path();
        open_saveas_popup = true;
      }
      ImGui::Separator();
      if (ImGui::MenuItem("Screenshot", "F12")) requestScreenshot();
      if (ImGui::MenuItem("Copy CLI command")) copyCli();
      if (export_job.valid()) {
        if (ImGui::MenuItem("Cancel export")) export_cancel = true;
      } else {
        if (ImGui::MenuItem("Export run...", nullptr, false, sim.world().stepCount() > 0))
          openExportDialog();
        rect("menu:export-run");
        if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
          ImGui::SetTooltip("the run simulated so far, as autorvo run writes it: trajectories.csv "
                            "(or .csv.gz), run.json, metrics.json; run or step first");
      }
      ImGui::Separator();
      if (ImGui::MenuItem("Quit", "Ctrl+Q")) guarded(Pending::Quit);
      ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit")) {
      if (ImGui::MenuItem(("Undo " + editor.undoLabel()).c_str(), "Ctrl+Z", false, editor.canUndo()))
        editor.undo();
      if (ImGui::MenuItem(("Redo " + editor.redoLabel()).c_str(), "Ctrl+Y", false, editor.canRedo()))
        editor.redo();
      ImGui::Separator();
      if (ImGui::MenuItem("Duplicate", "Ctrl+D")) editor.duplicateSelected();
      if (ImGui::MenuItem("Delete", "Del")) editor.deleteSelected();
      if (ImGui::MenuItem("Agent types...", nullptr, show_types)) show_types = !show_types;
      ImGui::Separator();
      if (ImGui::MenuItem("Start from the simulated state", nullptr, false,
                          sim.world().time() > 0.0 && sim.atLiveEnd()))
        takeSimulatedState();
      if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
        ImGui::SetTooltip("the agents as simulated now become the scene (t = 0); run or play to a "
                          "moment first");
      ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View")) {
      if (ImGui::MenuItem("Fit", "F")) fitScene();
      ImGui::MenuItem("Bounding disks", nullptr, &view.agents.bounding_disks);
      ImGui::MenuItem("Neighbour links", nullptr, &view.agents.neighbour_links);
      ImGui::MenuItem("Agent ids", nullptr, &view.agents.ids);
      ImGui::EndMenu();
    }
    ImGui::TextDisabled("|");
    // Toolbar buttons in the menu bar (the end-to-end test clicks these).
    if (ImGui::Button("Save")) save();
    rect("button:save");
    if (ImGui::Button("Shot")) requestScreenshot();
    rect("button:screenshot");
    if (ImGui::Button("Quit")) guarded(Pending::Quit);
    rect("button:quit");
    ImGui::TextDisabled("%s%s", editor.path().empty() ? "(unsaved scene)" : editor.path().c_str(),
                        editor.dirty() ? " *" : "");
    if (export_job.valid()) {
      ImGui::SameLine();
      ImGui::TextColored(ImVec4(0.1f, 0.3f, 0.6f, 1.f), "exporting the run: step %llu of %llu",
                         static_cast<unsigned long long>(export_done.load()),
                         static_cast<unsigned long long>(export_total.load()));
    } else if (!status.empty() && glfwGetTime() - status_time < 6.0) {
      ImGui::SameLine();
      ImGui::TextColored(ImVec4(0.1f, 0.45f, 0.1f, 1.f), "%s", status.substr(0, status.find('\n')).c_str());
    }
    ImGui::EndMainMenuBar();
  }

  void copyCli() {
    const std::string cmd = sim.cliCommand(editor.path());
    ImGui::SetClipboardText(cmd.c_str());
    note("copied: " + cmd + (editor.dirty() ? "  (save the scene first: it has unsaved edits)" : ""));
  }

  // ---- File > Export run ----
  void openExportDialog() {
    const std::string def = defaultExportDir(editor.scene(), sim.method());
    if (export_dir.empty() || export_dir == export_default) export_dir = def;
    export_default = def;
    export_error.clear();
    open_export_popup = true;
  }
  void startExport() {
    RunExportOptions o;
    o.dir = export_dir;
    o.compress = export_compress;
    o.scene_file = editor.path();  // saved since the run started: the file may hold it now
    export_cancel = false;
    export_done = 0;
    export_total = sim.world().stepCount();
    export_error.clear();
    export_job = std::async(std::launch::async, [this, h = sim.history(), o]() {
      return exportRun(h, o, [this](std::uint64_t done, std::uint64_t total) {
        export_done = done;
        export_total = total;
        return !export_cancel.load();
      });
    });
  }
  /// Every frame: takes the finished export's result.
  void pollExport() {
    if (!export_job.valid() ||
        export_job.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
      return;
    const RunExportResult r = export_job.get();
    note(r.message);
    if (!r.ok && !r.cancelled) {
      export_error = r.message;
      open_export_popup = true;  // back to the dialog, which shows what went wrong
    }
  }
  void finishExport() {
    export_cancel = true;
    if (export_job.valid()) export_job.wait();
  }

  void leftPanel() {
    ImGui::SetNextWindowPos(ImVec2(0, menu_h), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(kLeftW, fb_h - menu_h), ImGuiCond_Always);
    ImGui::Begin("Editor", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                        ImGuiWindowFlags_NoCollapse);
    ImGui::PushItemWidth(-150);  // room for the labels
    ImGui::TextUnformatted("Tool");
    int t = static_cast<int>(tool);
    ImGui::RadioButton("Select (S)", &t, 0);
    rect("tool:select");
    ImGui::SameLine();
    ImGui::RadioButton("Agent (A)", &t, 1);
    rect("tool:agent");
    ImGui::SameLine();
    ImGui::RadioButton("Obstacle (O)", &t, 2);
    rect("tool:obstacle");
    tool = static_cast<Tool>(t);
    if (tool == Tool::Agent) {
      typeCombo("place type", place_type, false);
      ImGui::TextWrapped("Click to place; drag to set the heading.");
    } else if (tool == Tool::Obstacle) {
      ImGui::TextWrapped("Click to add vertices; right-click or Enter closes, Esc cancels.");
    } else {
      ImGui::TextWrapped("Click/box-select, drag to move (Ctrl: with goals), drag the red handle "
                         "for the goal, the orange one for the heading. Wheel zooms, right-drag pans.");
    }
    if (!editable())
      ImGui::TextColored(ImVec4(0.7f, 0.3f, 0.f, 1.f), "Running: Reset (R) to edit at t = 0");
    ImGui::Separator();

    if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) sceneFields();
    if (ImGui::CollapsingHeader("Selection", ImGuiTreeNodeFlags_DefaultOpen)) selectionFields();
    ImGui::PopItemWidth();
    ImGui::End();
  }

  bool typeCombo(const char* label, std::string& value, bool with_agent_types) {
    bool changed = false;
    if (ImGui::BeginCombo(label, value.c_str())) {
      for (const AgentType& ty : editor.scene().types) {
        if (!with_agent_types && ty.name.find('#') != std::string::npos) continue;
        if (ImGui::Selectable(ty.name.c_str(), ty.name == value)) {
          value = ty.name;
          changed = true;
        }
      }
      ImGui::EndCombo();
    }
    return changed;
  }

  void sceneFields() {
    const Scene& s = editor.scene();
    std::string name = s.name;
    if (ImGui::InputText("name", &name))
      editor.editScene("name", [&](Scene& sc) { sc.name = name; }, "name");
    if (ImGui::IsItemDeactivated()) editor.endMerge();
    double dur = s.duration;
    if (ImGui::InputDouble("duration (s)", &dur, 1, 10, "%.1f") && dur > 0)
      editor.editScene("duration", [&](Scene& sc) { sc.duration = dur; }, "duration");
    int seed = static_cast<int>(s.seed);
    if (ImGui::InputInt("scene seed", &seed) && seed >= 0)
      editor.editScene("seed", [&](Scene& sc) { sc.seed = static_cast<std::uint64_t>(seed); }, "seed");
    double b[4] = {s.bounds_min.x, s.bounds_min.y, s.bounds_max.x, s.bounds_max.y};
    if (ImGui::InputScalarN("bounds", ImGuiDataType_Double, b, 4, nullptr, nullptr, "%.0f"))
      if (!editor.setBounds({b[0], b[1]}, {b[2], b[3]})) note("bounds: max must exceed min");
    if (ImGui::IsItemDeactivated()) editor.endMerge();
    ImGui::Text("%zu agents, %zu obstacles, %zu types", s.agents.size(), s.obstacles.size(),
                s.types.size());
    if (ImGui::Button("Agent types...")) show_types = true;
    rect("button:types");
  }

  void selectionFields() {
    const auto& sel = editor.selectedAgents();
    if (sel.empty() && editor.selectedObstacle() < 0) {
      ImGui::TextDisabled("nothing selected");
      return;
    }
    if (sel.size() > 1) {
      ImGui::Text("%zu agents selected", sel.size());
    } else if (sel.size() == 1) {
      const AgentDef* a = editor.findAgent(*sel.begin());
      if (!a) return;
      const AgentId id = a->id;
      ImGui::Text("agent %lld", static_cast<long long>(id));
      std::string type = a->type.substr(0, a->type.find('#'));
      if (typeCombo("type", type, false)) editor.setAgentType(id, type);
      double pos[2] = {a->position.x, a->position.y};
      if (ImGui::DragScalarN("position (m)", ImGuiDataType_Double, pos, 2, 0.05f))
        editor.editAgent(id, "position", [&](AgentDef& d) { d.position = {pos[0], pos[1]}; }, "pos");
      double hd = a->heading * kDeg;
      if (ImGui::DragScalar("heading (deg)", ImGuiDataType_Double, &hd, 0.5f))
        editor.setHeading(id, hd / kDeg);
      const int type_at = typeIndexOf(editor.scene(), a->type);
      const AgentType* agent_type =
          type_at >= 0 ? &editor.scene().types[static_cast<std::size_t>(type_at)] : nullptr;
      double sp = a->speed;
      const double zero = 0.0, hundred = 60.0;
      const double back = agent_type ? -agent_type->v_reverse : 0.0;  // a vehicle may start backing
      if (ImGui::DragScalar("speed (m/s)", ImGuiDataType_Double, &sp, 0.05f, &back, &hundred, "%.2f"))
        editor.editAgent(id, "speed", [&](AgentDef& d) { d.speed = sp; }, "speed");
      if (agent_type && agent_type->motion == MotionModel::Car) {
        double st = a->steer * kDeg;
        const double lo = -agent_type->phi_max * kDeg, hi = agent_type->phi_max * kDeg;
        if (ImGui::DragScalar("steering (deg)", ImGuiDataType_Double, &st, 0.2f, &lo, &hi, "%.1f"))
          editor.editAgent(id, "steering", [&](AgentDef& d) { d.steer = st / kDeg; }, "steer");
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("initial steering angle, + = left (steer_deg)");
      }
      double goal[2] = {a->goal.x, a->goal.y};
      if (ImGui::DragScalarN("goal (m)", ImGuiDataType_Double, goal, 2, 0.05f))
        editor.setGoal(id, {goal[0], goal[1]});
      double tol = a->goal_tolerance;
      const double tmin = 0.05, tmax = 20.0;
      if (ImGui::DragScalar("goal tolerance (m)", ImGuiDataType_Double, &tol, 0.02f, &tmin, &tmax, "%.2f"))
        editor.editAgent(id, "goal tolerance", [&](AgentDef& d) { d.goal_tolerance = tol; }, "tol");
      double ps = a->preferred_speed;
      if (ImGui::DragScalar("preferred speed (m/s)", ImGuiDataType_Double, &ps, 0.05f, &zero, &hundred, "%.2f"))
        editor.editAgent(id, "preferred speed", [&](AgentDef& d) { d.preferred_speed = ps; }, "pref");
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("0 = the method's default (AutoRVO: v_max/2)");
      if (ImGui::TreeNode("Overrides (this agent only)")) {
        const int ti = typeIndexOf(editor.scene(), a->type);
        if (ti >= 0) {
          AgentType ty = editor.scene().types[static_cast<std::size_t>(ti)];
          if (typeDynamics(ty, "ov"))
            editor.editAgentOverride(id, [&](AgentType& t) {
              const std::string n = t.name;
              t = ty;
              t.name = n;
            }, "ovr");
        }
        if (a->type.find('#') != std::string::npos && ImGui::Button("Clear overrides"))
          editor.clearAgentOverride(id);
        ImGui::TreePop();
      }
      if (ImGui::IsAnyItemActive() == false) editor.endMerge();
    }
    if (!sel.empty()) {
      if (ImGui::Button("Duplicate")) editor.duplicateSelected();
      ImGui::SameLine();
      if (ImGui::Button("Delete")) editor.deleteSelected();
    }
    const int ob = editor.selectedObstacle();
    if (ob >= 0) {
      ImGui::Text("obstacle %d", ob);
      const auto vs = editor.scene().obstacles[static_cast<std::size_t>(ob)].vertices;
      for (std::size_t i = 0; i < vs.size(); ++i) {
        ImGui::PushID(static_cast<int>(i));
        double v[2] = {vs[i].x, vs[i].y};
        if (ImGui::DragScalarN("##v", ImGuiDataType_Double, v, 2, 0.05f))
          editor.moveObstacleVertex(ob, static_cast<int>(i), {v[0], v[1]});
        ImGui::SameLine();
        if (ImGui::SmallButton("+")) {
          const Vec2 next = vs[(i + 1) % vs.size()];
          editor.insertObstacleVertex(ob, static_cast<int>(i), 0.5 * (vs[i] + next));
        }
        ImGui::SameLine();
        if (ImGui::SmallButton("-")) editor.removeObstacleVertex(ob, static_cast<int>(i));
        ImGui::PopID();
      }
      if (ImGui::Button("Delete obstacle")) editor.deleteObstacle(ob);
    }
  }

  /// Per-type fields; returns true when `t` changed.
  bool typeDynamics(AgentType& t, const char* id) {
    ImGui::PushID(id);
    bool ch = false;
    auto field = [&](const char* label, double& v, double lo, double hi, double scale = 1.0,
                     const char* fmt = "%.3f") {
      double shown = v * scale;
      const double a = lo * scale, b = hi * scale;
      if (ImGui::DragScalar(label, ImGuiDataType_Double, &shown, 0.01f * static_cast<float>(b - a) / 10.f,
                            &a, &b, fmt)) {
        v = shown / scale;
        ch = true;
      }
    };
    field("v_max (m/s)", t.v_max, 0.05, 60.0);
    field("a_max (m/s2)", t.a_max, 0.05, 20.0);
    field("b_max (m/s2)", t.b_max, 0.05, 20.0);
    if (t.motion == MotionModel::Pedestrian) field("a_turn_max (m/s2, 0 = a_max)", t.a_turn_max, 0.0, 20.0);
    if (t.motion == MotionModel::Car) {
      field("phi_max (deg)", t.phi_max, 0.01, 1.55, kDeg, "%.2f");
      field("phi_rate_max (deg/s)", t.phi_rate_max, 0.01, 6.0, kDeg, "%.2f");
      field("wheelbase L (m)", t.wheelbase, 0.1, 20.0);
    }
    field("width (m)", t.width, 0.05, 10.0);
    field("body_x_min (m)", t.body_x_min, -20.0, 20.0);
    field("body_x_max (m)", t.body_x_max, -20.0, 20.0);
    field("bounding radius (m)", t.bounding_radius, 0.05, 20.0);
    int code = t.type_code;
    if (ImGui::SliderInt("type_code", &code, 1, 100)) {
      t.type_code = code;
      ch = true;
    }
    if (ImGui::ColorEdit3("colour", t.color.data())) ch = true;
    ImGui::PopID();
    return ch;
  }

  void typesWindow() {
    if (!show_types) return;
    ImGui::SetNextWindowPos(ImVec2(kLeftW + 6, 0.36f * fb_h), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(430, 0.62f * fb_h), ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("Agent types", &show_types)) return ImGui::End();
    typeCombo("type", type_sel, true);
    const int ti = typeIndexOf(editor.scene(), type_sel);
    if (ti < 0) {
      type_sel = editor.scene().types.front().name;
      return ImGui::End();
    }
    static std::string new_name;
    ImGui::InputText("##newname", &new_name);
    ImGui::SameLine();
    if (ImGui::Button("New type from this")) {
      if (editor.addType(new_name, type_sel)) type_sel = new_name;
      else note("type name must be new, non-empty and without '#'");
    }
    AgentType ty = editor.scene().types[static_cast<std::size_t>(ti)];
    shapePreview(ty);  // on top: the shape stays in view while its circles are edited
    if (typeDynamics(ty, "type"))
      editor.editType(type_sel, "edit type " + type_sel, [&](AgentType& t) { t = ty; }, "typefields");
    ImGui::Separator();
    ImGui::TextUnformatted("CTMAT circles (body frame: x forward, y left; m)");
    const auto circles = ty.shape.circles;
    for (std::size_t i = 0; i < circles.size(); ++i) {
      ImGui::PushID(static_cast<int>(i));
      double c[3] = {circles[i].c.x, circles[i].c.y, circles[i].r};
      ImGui::SetNextItemWidth(230);
      if (ImGui::DragScalarN("##c", ImGuiDataType_Double, c, 3, 0.01f) && c[2] > 0.0)
        editor.setTypeCircle(type_sel, static_cast<int>(i), Circle{{c[0], c[1]}, c[2]}, "circle");
      ImGui::SameLine();
      ImGui::Text("%zu", i);
      ImGui::SameLine();
      if (ImGui::SmallButton("remove")) editor.removeTypeCircle(type_sel, static_cast<int>(i));
      ImGui::PopID();
    }
    if (ImGui::Button("Add circle")) {
      const Circle last = circles.empty() ? Circle{{0, 0}, 0.3} : circles.back();
      editor.addTypeCircle(type_sel, Circle{last.c + Vec2{0.3, 0.0}, last.r});
    }
    ImGui::TextUnformatted("Edges (tuples)");
    const auto edges = ty.shape.edges;
    for (std::size_t e = 0; e < edges.size(); ++e) {
      ImGui::PushID(1000 + static_cast<int>(e));
      ImGui::Text("%d - %d", edges[e].first, edges[e].second);
      ImGui::SameLine();
      if (ImGui::SmallButton("remove")) editor.removeTypeEdge(type_sel, static_cast<int>(e));
      ImGui::PopID();
    }
    static int ei = 0, ej = 1;
    ImGui::SetNextItemWidth(120);
    ImGui::InputInt2("##edge", &ei);
    ImGui::SameLine();
    if (ImGui::Button("Add edge") && !editor.addTypeEdge(type_sel, ei, ej))
      note("edge needs two different existing circles, not already joined");
    if (ImGui::IsAnyItemActive() == false) editor.endMerge();
    ImGui::End();
  }

  /// The CTMAT drawn live: circles (outlines), tuple hulls (tangent lines), body box, axes.
  void shapePreview(const AgentType& t) {
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const ImVec2 size(avail.x, 130.f);
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    ImGui::InvisibleButton("preview", size);
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(p0, ImVec2(p0.x + size.x, p0.y + size.y), IM_COL32(255, 255, 255, 255));
    const double half_w = std::max(std::abs(t.body_x_max - t.body_x_min) * 0.6 + 0.5, t.width);
    const double cx = 0.5 * (t.body_x_min + t.body_x_max);
    const double s = std::min(size.x / (2.0 * half_w), size.y / (1.6 * t.width + 1.0));
    auto P = [&](Vec2 b) {
      return ImVec2(static_cast<float>(p0.x + size.x * 0.5 + (b.x - cx) * s),
                    static_cast<float>(p0.y + size.y * 0.5 - b.y * s));
    };
    dl->AddRect(P({t.body_x_min, 0.5 * t.width}), P({t.body_x_max, -0.5 * t.width}),
                IM_COL32(150, 150, 150, 255));
    const ImU32 fill = IM_COL32(static_cast<int>(t.color[0] * 255), static_cast<int>(t.color[1] * 255),
                                static_cast<int>(t.color[2] * 255), 255);
    for (const Tuple& tu : t.shape.tuples()) {
      // Outer tangents of the two discs.
      const Vec2 d = tu.b.c - tu.a.c;
      const double L = norm(d);
      if (L > 1e-9 && L > std::abs(tu.a.r - tu.b.r)) {
        const Vec2 u = (1.0 / L) * d, n{-u.y, u.x};
        const double sb = (tu.a.r - tu.b.r) / L, cb = std::sqrt(std::max(0.0, 1.0 - sb * sb));
        for (double side : {1.0, -1.0}) {
          const Vec2 m = sb * u + side * cb * n;
          dl->AddLine(P(tu.a.c + tu.a.r * m), P(tu.b.c + tu.b.r * m), fill, 2.f);
        }
      }
    }
    for (std::size_t i = 0; i < t.shape.circles.size(); ++i) {
      const Circle& c = t.shape.circles[i];
      dl->AddCircle(P(c.c), static_cast<float>(c.r * s), fill, 0, 2.f);
      char lbl[24];
      std::snprintf(lbl, sizeof lbl, "%zu", i);
      dl->AddText(P(c.c), IM_COL32(0, 0, 0, 255), lbl);
    }
    dl->AddLine(P({0, 0}), P({0.5, 0}), IM_COL32(200, 0, 0, 255), 1.5f);
    dl->AddLine(P({0, 0}), P({0, 0.5}), IM_COL32(0, 150, 0, 255), 1.5f);
  }

  void rightPanel() {
    const float x = fb_w - kRightW;
    const float h_sim = 250.f;
    const float h_avail = fb_h - menu_h;
    const float h_params = std::max(150.f, 0.42f * (h_avail - h_sim));
    ImGui::SetNextWindowPos(ImVec2(x, menu_h), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(kRightW, h_sim), ImGuiCond_Always);
    ImGui::Begin("Simulation", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                            ImGuiWindowFlags_NoCollapse);
    simulationPanel();
    ImGui::End();
    ImGui::SetNextWindowPos(ImVec2(x, menu_h + h_sim), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(kRightW, h_params), ImGuiCond_Always);
    ImGui::Begin("Parameters", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                            ImGuiWindowFlags_NoCollapse);
    parametersPanel();
    ImGui::End();
    ImGui::SetNextWindowPos(ImVec2(x, menu_h + h_sim + h_params), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(kRightW, h_avail - h_sim - h_params), ImGuiCond_Always);
    ImGui::Begin("Inspector", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                           ImGuiWindowFlags_NoCollapse);
    inspectorPanel();
    ImGui::End();
  }

  void simulationPanel() {
    if (ImGui::Button(playing ? "Pause" : "Play", ImVec2(60, 0))) playing = !playing;
    rect("button:play");
    ImGui::SameLine();
    if (ImGui::Button("Step")) {
      playing = false;
      sim.step();
    }
    rect("button:step");
    ImGui::SameLine();
    if (ImGui::Button("Reset")) resetSim();
    rect("button:reset");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    ImGui::SliderFloat("speed", &speed, 0.1f, 8.f, "x%.2f", ImGuiSliderFlags_Logarithmic);
    // Method switch (from the registry).
    std::string m = sim.method();
    ImGui::SetNextItemWidth(130);
    if (ImGui::BeginCombo("method", m.c_str())) {
      for (const auto& e : MethodRegistry::instance().all())
        if (ImGui::Selectable(e.name.c_str(), e.name == m)) {
          sim.setMethod(e.name);
          inspect_key = ~0ull;
        }
      ImGui::EndCombo();
    }
    rect("combo:method");
    ImGui::SameLine();
    int seed = static_cast<int>(sim.seed());
    ImGui::SetNextItemWidth(90);
    if (ImGui::InputInt("seed", &seed) && seed >= 0) {
      sim.setSeed(static_cast<std::uint64_t>(seed));
      resetSim();
    }
    // Timeline.
    const int n = static_cast<int>(sim.timeline().size());
    int cur = sim.cursor();
    ImGui::SetNextItemWidth(-60);
    if (ImGui::SliderInt("##timeline", &cur, 0, std::max(0, n - 1), "")) {
      playing = false;
      sim.scrub(cur);
    }
    rect("slider:timeline");
    ImGui::SameLine();
    ImGui::Text("%.2f s", sim.shown().time);
    if (!sim.atLiveEnd())
      ImGui::TextColored(ImVec4(0.7f, 0.3f, 0.f, 1.f), "scrubbed: Play/Step continues from here");
    ImGui::Separator();
    const Stats& st = sim.stats();
    ImGui::Text("t = %.2f s   step %llu   agents %d   at goal %d", sim.world().time(),
                static_cast<unsigned long long>(sim.world().stepCount()), st.agents, st.at_goal);
    const ImVec4 bad(0.85f, 0.1f, 0.1f, 1.f), ok(0.1f, 0.5f, 0.1f, 1.f);
    ImGui::TextColored(st.collision_pairs + st.obstacle_hits > 0 ? bad : ok,
                       "collisions now %d (+%d obstacle), since reset %d", st.collision_pairs,
                       st.obstacle_hits, st.collisions_total);
    ImGui::Text("min separation now %s   run %s", fmtDist(st.min_separation).c_str(),
                fmtDist(st.min_separation_run).c_str());
    ImGui::Text("step %.2f ms   decide %.1f us/agent", st.step_ms, st.decide_us);
    ImGui::Separator();
    ImGui::TextUnformatted("Overlays:");
    ImGui::SameLine();
    ImGui::Checkbox("fans", &view.inspection.fans);
    ImGui::SameLine();
    ImGui::Checkbox("samples", &view.inspection.samples);
    ImGui::SameLine();
    ImGui::Checkbox("links", &view.inspection.neighbours);
    ImGui::SameLine();
    ImGui::Checkbox("h/d", &view.inspection.directions);
    ImGui::Checkbox("later fans", &view.inspection.fans_later);
    ImGui::SameLine();
    ImGui::Checkbox("label", &view.inspection.labels);
    ImGui::SameLine();
    float sh = static_cast<float>(view.inspection.sample_horizon);
    ImGui::SetNextItemWidth(60);
    if (ImGui::DragFloat("ahead s", &sh, 0.05f, -1.f, 10.f, sh < 0 ? "H_c" : "%.1f"))
      view.inspection.sample_horizon = sh;
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("candidates are drawn where their constant controls lead after this time "
                        "(below 0: the decision's horizon H_c)");
    ImGui::SameLine();
    float tr = static_cast<float>(view.trails_s);
    ImGui::SetNextItemWidth(90);
    if (ImGui::SliderFloat("trails s", &tr, 0.f, 20.f, "%.0f")) view.trails_s = tr;
  }

  static std::string fmtDist(double d) {
    if (!std::isfinite(d)) return "-";
    char b[32];
    std::snprintf(b, sizeof b, "%.3f m", d);
    return b;
  }

  void parametersPanel() {
    if (ImGui::Button("Copy CLI command")) copyCli();
    rect("button:copy-cli");
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s", sim.cliCommand(editor.path()).c_str());
    ImGui::SameLine();
    if (ImGui::Button("Store in scene")) editor.setSceneParams(sim.params());
    rect("button:store-params");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("write these values into the scene's \"params\" (undoable)");
    ImGui::SameLine();
    if (ImGui::Button("Revert")) sim.setParams(editor.scene().params);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("back to the scene's parameter values");
    ImGui::SetNextItemWidth(-1);
    ImGui::InputTextWithHint("##filter", "filter (e.g. autorvo.)", &param_filter);
    // One widget per entry of the parameter table, grouped by prefix; nothing is hand-listed.
    std::string group;
    bool group_open = false;
    for (const ParamSpec& spec : ParamTable::instance().all()) {
      if (!param_filter.empty() && spec.name.find(param_filter) == std::string::npos) continue;
      const std::string g = spec.name.substr(0, spec.name.find('.'));
      if (g != group) {
        if (group_open) ImGui::TreePop();
        group = g;
        ImGui::SetNextItemOpen(g == sim.method() || !param_filter.empty(), ImGuiCond_Once);
        group_open = ImGui::TreeNode(g.c_str());
      }
      if (!group_open) continue;
      paramWidget(spec);
    }
    if (group_open) ImGui::TreePop();
  }

  void paramWidget(const ParamSpec& spec) {
    ImGui::PushID(spec.name.c_str());
    const std::string short_name = spec.name.substr(spec.name.find('.') + 1);
    const std::string label =
        short_name + (spec.units.empty() || spec.units == "1" ? "" : " (" + spec.units + ")");
    double v = sim.params().get(spec.name);
    const double def = spec.default_value;
    bool changed = false;
    ImGui::SetNextItemWidth(150);
    switch (spec.kind) {
      case ParamKind::Real: {
        const bool finite = std::isfinite(spec.min) && std::isfinite(spec.max) &&
                            spec.max - spec.min < 1e7;
        if (finite) {
          const bool logscale = spec.min > 0 && spec.max / spec.min > 100;
          changed = ImGui::SliderScalar(label.c_str(), ImGuiDataType_Double, &v, &spec.min, &spec.max,
                                        "%.4g", logscale ? ImGuiSliderFlags_Logarithmic : 0);
        } else {
          changed = ImGui::InputDouble(label.c_str(), &v, 0, 0, "%.6g", ImGuiInputTextFlags_EnterReturnsTrue);
        }
        break;
      }
      case ParamKind::Int: {
        int i = static_cast<int>(v);
        if (spec.max - spec.min <= 1000) {
          const int lo = static_cast<int>(spec.min), hi = static_cast<int>(spec.max);
          changed = ImGui::SliderInt(label.c_str(), &i, lo, hi);
        } else {
          changed = ImGui::InputInt(label.c_str(), &i);
        }
        v = i;
        break;
      }
      case ParamKind::Bool: {
        bool b = v != 0.0;
        changed = ImGui::Checkbox(label.c_str(), &b);
        v = b ? 1.0 : 0.0;
        break;
      }
      case ParamKind::Choice: {
        int c = static_cast<int>(v);
        const std::string cur = c >= 0 && c < static_cast<int>(spec.choices.size()) ? spec.choices[c] : "?";
        if (ImGui::BeginCombo(label.c_str(), cur.c_str())) {
          for (std::size_t k = 0; k < spec.choices.size(); ++k)
            if (ImGui::Selectable(spec.choices[k].c_str(), static_cast<int>(k) == c)) {
              v = static_cast<double>(k);
              changed = true;
            }
          ImGui::EndCombo();
        }
        break;
      }
    }
    rect("param:" + spec.name);
    if (ImGui::IsItemHovered()) {
      ImGui::BeginTooltip();
      ImGui::PushTextWrapPos(360);
      ImGui::Text("%s", spec.name.c_str());
      ImGui::TextWrapped("%s", spec.doc.c_str());
      if (spec.kind == ParamKind::Real || spec.kind == ParamKind::Int)
        ImGui::TextDisabled("range [%g, %g] %s, default %g", spec.min, spec.max, spec.units.c_str(), def);
      ImGui::TextDisabled("right-click: reset to default");
      ImGui::PopTextWrapPos();
      ImGui::EndTooltip();
    }
    if (ImGui::IsItemClicked(ImGuiMouseButton_Right)) {
      v = def;
      changed = true;
    }
    if (changed) {
      const std::string err = sim.setParam(spec.name, v);
      if (!err.empty()) note(err);
      inspect_key = ~0ull;
    }
    if (v != sim.scene().params.get(spec.name)) {
      ImGui::SameLine();
      ImGui::TextColored(ImVec4(0.8f, 0.4f, 0.f, 1.f), "*");
    }
    ImGui::PopID();
  }

  void inspectorPanel() {
    const AgentId id = singleSelection();
    if (id < 0) {
      ImGui::TextWrapped("Click an agent to inspect its decision: neighbours, fan spaces, every "
                         "sampled candidate (coloured by cost; grey = over the speed limit, red = "
                         "collision) and the chosen one.");
      return;
    }
    const Agent* a = nullptr;
    for (const Agent& x : sim.shown().agents)
      if (x.id == id) a = &x;
    if (!a) return ImGui::TextDisabled("agent %lld is not in the world", static_cast<long long>(id));
    const AgentType& t = sim.world().types()[a->type_index];
    const Vec2 c = footprintCentreOf(t, a->state);
    ImGui::Text("agent %lld  %s  behaviour %s%s", static_cast<long long>(id), t.name.c_str(),
                behaviourName(a->behaviour), a->reached_goal ? "  (at goal)" : "");
    ImGui::Text("p (%.2f, %.2f) m  heading %.1f deg", c.x, c.y, a->state.theta * kDeg);
    ImGui::Text("v %.2f m/s  controls u_t %.2f  u_phi %.2f", a->state.v, a->last_controls.u_t,
                a->last_controls.u_phi);
    ImGui::Text("goal (%.1f, %.1f)  distance %.2f m", a->goal.x, a->goal.y, norm(a->goal - c));
    if (a->safety_brake)
      ImGui::TextColored(ImVec4(1.0f, 0.6f, 0.2f, 1.0f),
                         "safety shield: braking (the choice below was not safe jointly)");
    if (!sim.atLiveEnd()) return ImGui::TextDisabled("(inspection at the live end of the timeline)");
    const Inspection& in = inspection;
    if (in.agent < 0) {
      ImGui::TextWrapped("The method '%s' has no inspector (AutoRVO fills one).", sim.method().c_str());
      return;
    }
    ImGui::Separator();
    ImGui::Text("neighbours %zu (D_n %.1f m)   gaps %zu   goal free now %s / later %s",
                in.neighbours.size(), in.neighbour_range, in.gaps.size(), in.goal_free_now ? "yes" : "no",
                in.goal_free_later ? "yes" : "no");
    ImGui::Text("h %.1f deg  d %.1f deg%s%s%s%s", in.goal_direction * kDeg, in.preferred_direction * kDeg,
                in.detour ? "  detour" : "", in.waited ? "  wait" : "", in.sped_up ? "  speed-up" : "",
                in.escaped ? "  escape" : "");
    if (in.path_remaining > 0.0)
      ImGui::Text("routed: h aims at (%.1f, %.1f), +%.1f m", in.target.x, in.target.y, in.path_remaining);
    if (in.fell_in_behind) ImGui::Text("falls in behind: h clears behind the vehicles ahead (kappa_follow)");
    if (in.orbit_breaker) ImGui::Text("orbit breaker: goal inside turning circle");
    if (in.makes_way_for >= 0)
      ImGui::Text("liveness: makes way for agent %lld", static_cast<long long>(in.makes_way_for));
    else if (in.waits_for >= 0)
      ImGui::Text("liveness: stuck %.1f s, waits for agent %lld%s", in.since_progress,
                  static_cast<long long>(in.waits_for), in.boxed_in ? " (boxed in)" : "");
    else if (in.reversing)
      ImGui::Text("backing out of a jam");
    if (in.stepped_back) ImGui::Text("no way forward: steps back (whole circle sampled)");
    if (std::isfinite(in.unwind_steer))
      ImGui::Text("standing: wheels turn to phi %.1f deg", in.unwind_steer * kDeg);
    ImGui::Text("v_max1 %s  v_max2 %.2f  v_max3 %.2f  -> v %.2f m/s",
                std::isfinite(in.v_max1) ? std::to_string(in.v_max1).substr(0, 5).c_str() : "inf",
                in.v_max2, in.v_max3, in.preferred_speed);
    ImGui::Text("H_c %.2f s  candidates %zu, feasible %d%s%s", in.horizon, in.candidates.size(), in.feasible_count,
                in.relaxed ? "  (relaxed)" : "", in.fallback ? "  (FALLBACK)" : "");
    if (in.chosen >= 0 && in.chosen < static_cast<int>(in.candidates.size())) {
      const InspectedCandidate& ch = in.candidates[static_cast<std::size_t>(in.chosen)];
      ImGui::Text("chosen v %.2f m/s  %s %.1f deg  F = %.4g", ch.v, in.pedestrian ? "theta" : "phi",
                  ch.steer * kDeg, ch.cost);
      ImGui::Text("f1..f5  %.3g  %.3g  %.3g  %.3g  %.3g", ch.f[0], ch.f[1], ch.f[2], ch.f[3], ch.f[4]);
      ImGui::Text("weighted %.3g  %.3g  %.3g  %.3g  %.3g", ch.f_norm[0], ch.f_norm[1], ch.f_norm[2],
                  ch.f_norm[3], ch.f_norm[4]);
    }
    if (ImGui::TreeNode("neighbours")) {
      for (const InspectedNeighbour& n : in.neighbours)
        ImGui::Text("%s %lld  gap %.2f  margin %.2f  buffer %.2f  w %.2f", n.obstacle ? "obstacle" : "agent",
                    static_cast<long long>(n.obstacle ? n.index : n.id), n.gap, n.margin, n.buffer,
                    n.type_weight);
      ImGui::TreePop();
    }
    if (ImGui::TreeNode("candidates")) {
      if (ImGui::BeginTable("cands", 5, ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY,
                            ImVec2(0, 160))) {
        ImGui::TableSetupColumn("v");
        ImGui::TableSetupColumn("steer deg");
        ImGui::TableSetupColumn("F");
        ImGui::TableSetupColumn("clear m");
        ImGui::TableSetupColumn("reject");
        ImGui::TableHeadersRow();
        for (std::size_t k = 0; k < in.candidates.size(); ++k) {
          const InspectedCandidate& cd = in.candidates[k];
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::Text(static_cast<int>(k) == in.chosen ? "> %.2f" : "%.2f", cd.v);
          ImGui::TableNextColumn();
          ImGui::Text("%.1f", cd.steer * kDeg);
          ImGui::TableNextColumn();
          ImGui::Text("%.4g", cd.cost);
          ImGui::TableNextColumn();
          ImGui::Text("%.2f", cd.min_clearance);
          ImGui::TableNextColumn();
          ImGui::TextUnformatted(rejectReasonName(cd.reason));
        }
        ImGui::EndTable();
      }
      ImGui::TreePop();
    }
  }

  /// File > New from generator: every field of GeneratorForm, every knob of the chosen family
  /// from the generator's table (range, unit and doc in the tooltips).
  void generatorDialog() {
    if (!ImGui::BeginPopupModal("New from generator", nullptr, ImGuiWindowFlags_AlwaysAutoResize))
      return;
    GeneratorForm& f = gen_form;
    const auto& families = generatorFamilies();
    ImGui::SetNextItemWidth(260);
    if (ImGui::BeginCombo("family", f.familyInfo().name.c_str())) {
      for (int i = 0; i < static_cast<int>(families.size()); ++i) {
        if (ImGui::Selectable(families[static_cast<std::size_t>(i)].name.c_str(), i == f.family))
          f.selectFamily(i);
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", families[static_cast<std::size_t>(i)].doc.c_str());
      }
      ImGui::EndCombo();
    }
    rect("gen:family");
    ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + 460);
    ImGui::TextDisabled("%s", f.familyInfo().doc.c_str());
    ImGui::PopTextWrapPos();
    int seed = static_cast<int>(std::min<std::uint64_t>(f.seed, 2147483647u));
    ImGui::SetNextItemWidth(160);
    if (ImGui::InputInt("seed", &seed)) f.seed = static_cast<std::uint64_t>(std::max(0, seed));
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("the scene is a function of the seed and these settings; seeds from 1000 on "
                        "are kept for reporting (issue 20)");
    ImGui::SameLine();
    if (ImGui::Button("next seed")) ++f.seed;
    int mode = static_cast<int>(f.count);
    ImGui::RadioButton("family default", &mode, 0);
    ImGui::SameLine();
    ImGui::RadioButton("agents", &mode, 1);
    ImGui::SameLine();
    ImGui::RadioButton("density", &mode, 2);
    f.count = static_cast<GeneratorForm::Count>(mode);
    if (f.count == GeneratorForm::Count::Agents) {
      ImGui::SetNextItemWidth(200);
      ImGui::SliderInt("agents##n", &f.agents, 1, kGeneratorMaxAgents);
    } else if (f.count == GeneratorForm::Count::Density) {
      float d = static_cast<float>(f.density);
      ImGui::SetNextItemWidth(200);
      if (ImGui::SliderFloat("per 100 m^2", &d, 0.1f, static_cast<float>(kGeneratorMaxDensity), "%.2f"))
        f.density = d;
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("agents per 100 m^2 of the family's conflict zone (every agent starts in "
                          "it or crosses it)");
    } else {
      ImGui::TextDisabled("%d agents", f.familyInfo().default_agents);
    }
    ImGui::Checkbox("custom mix", &f.custom_mix);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("shares of the agent types (normalised); off: the family's");
    if (f.custom_mix) {
      for (auto& [name, share] : f.mix) {
        float v = static_cast<float>(share);
        ImGui::SetNextItemWidth(200);
        if (ImGui::SliderFloat(("mix " + name).c_str(), &v, 0.f, 1.f, "%.2f")) share = v;
      }
    }
    if (!f.familyInfo().knobs.empty()) {
      ImGui::Separator();
      ImGui::TextUnformatted("knobs");
    }
    for (std::size_t k = 0; k < f.familyInfo().knobs.size(); ++k) {
      const GeneratorKnob& knob = f.familyInfo().knobs[k];
      double& value = f.knobs[k];
      ImGui::SetNextItemWidth(200);
      if (knob.integer && knob.hi - knob.lo == 1.0) {
        bool on = value != knob.lo;
        if (ImGui::Checkbox(knob.name.c_str(), &on)) value = on ? knob.hi : knob.lo;
      } else if (knob.integer) {
        int v = static_cast<int>(value);
        if (ImGui::SliderInt(knob.name.c_str(), &v, static_cast<int>(knob.lo), static_cast<int>(knob.hi)))
          value = v;
      } else {
        float v = static_cast<float>(value);
        if (ImGui::SliderFloat(knob.name.c_str(), &v, static_cast<float>(knob.lo),
                               static_cast<float>(knob.hi), "%.2f"))
          value = v;
      }
      rect("gen:knob:" + knob.name);
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s\n%s in [%g, %g]%s, default %g", knob.doc.c_str(),
                          knob.integer ? "integer" : "number", knob.lo, knob.hi,
                          knob.unit == "1" ? "" : (" " + knob.unit).c_str(), knob.def);
    }
    ImGui::TextDisabled("%s", generatorCommand(f.request()).c_str());
    if (!gen_error.empty()) ImGui::TextColored(ImVec4(0.8f, 0.1f, 0.1f, 1.f), "%s", gen_error.c_str());
    if (ImGui::Button("Generate")) {
      ImGui::CloseCurrentPopup();
      gen_request = f.request();
      guarded(Pending::Generate);
    }
    rect("gen:generate");
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) {
      gen_error.clear();
      ImGui::CloseCurrentPopup();
    }
    rect("gen:cancel");
    modal_open = true;
    ImGui::EndPopup();
  }

  void dialogs() {
    modal_open = false;
    if (open_unsaved_popup) ImGui::OpenPopup("Unsaved changes");
    if (open_open_popup) {
      path_buffer = editor.path().empty() ? "scenes/" : fs::path(editor.path()).parent_path().string() + "/";
      ImGui::OpenPopup("Open scene");
    }
    if (open_saveas_popup) ImGui::OpenPopup("Save scene as");
    if (open_generator_popup) ImGui::OpenPopup("New from generator");
    if (open_export_popup) ImGui::OpenPopup("Export run");
    open_unsaved_popup = open_open_popup = open_saveas_popup = open_generator_popup = false;
    open_export_popup = false;
    exportDialog();
    generatorDialog();

    if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::Text("The scene has unsaved changes.");
      if (ImGui::Button("Save")) {
        ImGui::CloseCurrentPopup();
        if (editor.path().empty()) {
          path_buffer = "untitled.json";
          open_saveas_popup = true;
        } else if (saveTo("")) {
          perform(pending);
        }
      }
      rect("popup:save");
      ImGui::SameLine();
      if (ImGui::Button("Discard")) {
        ImGui::CloseCurrentPopup();
        perform(pending);
      }
      rect("popup:discard");
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) {
        pending = Pending::None;
        ImGui::CloseCurrentPopup();
      }
      rect("popup:cancel");
      modal_open = true;
      ImGui::EndPopup();
    }
    if (ImGui::BeginPopupModal("Open scene", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::SetNextItemWidth(420);
      const bool enter = ImGui::InputText("path", &path_buffer, ImGuiInputTextFlags_EnterReturnsTrue);
      // The .json files next to the typed path.
      std::error_code ec;
      const fs::path dir = fs::path(path_buffer).has_filename() && !fs::is_directory(path_buffer, ec)
                               ? fs::path(path_buffer).parent_path()
                               : fs::path(path_buffer);
      ImGui::BeginChild("files", ImVec2(420, 200), true);
      std::vector<std::string> files;
      for (const auto& e : fs::directory_iterator(dir.empty() ? "." : dir, ec))
        if (e.path().extension() == ".json") files.push_back(e.path().string());
      std::sort(files.begin(), files.end());
      for (const std::string& f : files) {
        if (ImGui::Selectable(f.c_str(), f == path_buffer)) path_buffer = f;
        rect("popup:open-file:" + f);
      }
      ImGui::EndChild();
      if (ImGui::Button("Open") || enter) {
        ImGui::CloseCurrentPopup();
        openScene(path_buffer);
      }
      rect("popup:open");
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
      rect("popup:open-cancel");
      modal_open = true;
      ImGui::EndPopup();
    }
    if (ImGui::BeginPopupModal("Save scene as", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::SetNextItemWidth(420);
      const bool enter = ImGui::InputText("path", &path_buffer, ImGuiInputTextFlags_EnterReturnsTrue);
      if (ImGui::Button("Save") || enter) {
        ImGui::CloseCurrentPopup();
        if (saveTo(path_buffer) && pending != Pending::None) perform(pending);
      }
      rect("popup:saveas");
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) {
        pending = Pending::None;
        ImGui::CloseCurrentPopup();
      }
      rect("popup:saveas-cancel");
      modal_open = true;
      ImGui::EndPopup();
    }
  }

  void exportDialog() {
    if (!ImGui::BeginPopupModal("Export run", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
    ImGui::Text("The run from t = 0 to %.2f s (%llu steps, seed %llu)", sim.world().time(),
                static_cast<unsigned long long>(sim.world().stepCount()),
                static_cast<unsigned long long>(sim.runSeed()));
    ImGui::TextDisabled("written as autorvo run writes it: trajectories, run.json, metrics.json");
    if (const std::size_t n = sim.liveChanges())
      ImGui::TextColored(ImVec4(0.7f, 0.4f, 0.f, 1.f),
                         "%zu method/parameter changes during the run: listed in run.json "
                         "(live_changes);\nautorvo run replays it only up to the first",
                         n);
    if (editor.path().empty() || editor.dirty())
      ImGui::TextColored(ImVec4(0.7f, 0.4f, 0.f, 1.f),
                         "the scene has unsaved edits or no file: a copy goes to "
                         "FOLDER/scene.json and run.json names it");
    ImGui::SetNextItemWidth(420);
    const bool enter = ImGui::InputText("folder", &export_dir, ImGuiInputTextFlags_EnterReturnsTrue);
    rect("popup:export-folder");
    ImGui::Checkbox("Compress (gzip)", &export_compress);
    rect("popup:export-compress");
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("trajectories.csv.gz (zlib) instead of trajectories.csv, as autorvo run "
                        "--compress; render, scene-from-run and every trajectory reader take either");
    std::error_code ec;
    if (fs::exists(fs::path(export_dir) / "run.json", ec))
      ImGui::TextColored(ImVec4(0.7f, 0.4f, 0.f, 1.f), "the folder holds a run: its files are replaced");
    if (!export_error.empty()) {
      ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + 520.f);
      ImGui::TextColored(ImVec4(0.8f, 0.1f, 0.1f, 1.f), "%s", export_error.c_str());
      ImGui::PopTextWrapPos();
    }
    if ((ImGui::Button("Export") || enter) && !export_job.valid()) {
      ImGui::CloseCurrentPopup();
      startExport();
    }
    rect("popup:export");
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    rect("popup:export-cancel");
    modal_open = true;
    ImGui::EndPopup();
  }

  void timelineHint() {
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    char b[160];
    std::snprintf(b, sizeof b, "%s  t = %.2f s  %s", sim.method().c_str(), sim.shown().time,
                  playing ? "playing" : (editable() ? "editing (t = 0)" : "paused"));
    dl->AddText(ImVec2(kLeftW + 10, fb_h - 22.f), IM_COL32(30, 30, 30, 255), b);
  }

  int frame() {
    glfwPollEvents();
    if (glfwWindowShouldClose(window)) {
      glfwSetWindowShouldClose(window, GLFW_FALSE);
      guarded(Pending::Quit);
    }
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    if (opt.monkey > 0 && !monkey_finished) {
      monkeyFrame();
      monkey_layout = layout;
    }
    ImGui::NewFrame();
    layout.clear();

    pollExport();
    shortcuts();
    menuBar();
    leftPanel();
    rightPanel();
    typesWindow();
    dialogs();
    viewportInput();
    syncSimulation();
    updateInspection();
    drawViewportDecorations();
    timelineHint();
    ImGui::Render();

    buildView(sim, editor.selectedAgents(), &inspection, view, rs);
    glViewport(0, 0, fb_w, fb_h);
    render::Camera cam;
    cam.width = fb_w;
    cam.height = fb_h;
    cam.centre = cam_centre;
    cam.pixels_per_metre = ppm;
    render::RenderStyle style;
    style.legend = false;  // the panels cover the corners; the Agent types window shows colours
    style.clock = false;
    renderer.draw(rs, cam, style);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    ++frame_no;
    const bool last = opt.frames >= 0 && frame_no >= opt.frames;
    if (last && !opt.screenshot.empty()) requestScreenshot(opt.screenshot);
    if (screenshot_requested) {
      writeScreenshot();
      screenshot_requested = false;
    }
    glfwSwapBuffers(window);
    writeLayout();  // only with --layout (scripted tests): a few hundred bytes per frame
    if (should_quit && opt.monkey > 0 && !monkey_finished) {
      should_quit = false;  // File > Quit or a popup's Discard: the monkey's run goes on
      ++monkey_quits;
    }
    return last || should_quit;
  }
};

}  // namespace

int runApp(const AppOptions& opt) {
  initialiseRegistry();
  auto app = std::make_unique<App>();
  App& a = *app;
  a.opt = opt;
  a.show_types = opt.show_types;
  if (!opt.generator.empty()) {
    const auto& fams = generatorFamilies();
    for (std::size_t i = 0; i < fams.size(); ++i)
      if (fams[i].name == opt.generator) a.gen_form.selectFamily(static_cast<int>(i));
    a.open_generator_popup = true;
  }
  a.view.inspection.sample_horizon = opt.sample_horizon;
  a.view.inspection.sample_px = 3.5f;
  if (opt.tool == "agent") a.tool = Tool::Agent;
  if (opt.tool == "obstacle") a.tool = Tool::Obstacle;

  // Scene and parameters first: bad input fails before a window opens.
  if (!opt.scene.empty()) {
    try {
      a.editor.open(opt.scene);
    } catch (const InputErrors& e) {
      for (const InputError& err : e.errors()) std::cerr << err.format() << "\n";
      return 3;
    }
  }
  try {
    a.sim.load(a.editor.scene());
  } catch (const std::exception& e) {
    std::cerr << "autorvo-gui: " << e.what() << "\n";
    return 3;
  }
  if (!opt.method.empty() && !a.sim.setMethod(opt.method)) {
    std::cerr << "autorvo-gui: unknown method '" << opt.method << "'\n";
    return 2;
  }
  for (const auto& [k, v] : opt.sets) {
    ParamSet p = a.sim.params();
    if (!ParamTable::instance().find(k)) {
      std::cerr << "autorvo-gui: --set: unknown parameter '" << k << "' (did you mean '"
                << ParamTable::instance().nearest(k) << "'?)\n";
      return 2;
    }
    if (auto e = p.setFromString(k, v)) {
      std::cerr << "autorvo-gui: --set " << k << ": " << *e << "\n";
      return 2;
    }
    a.sim.setParams(p);
  }
  a.sim_revision = a.editor.revision();
  if (opt.steps > 0) a.sim.run(opt.steps);
  if (opt.inspect >= 0) a.editor.selectAgent(opt.inspect);
  if (const AgentDef* d = a.editor.findAgent(opt.inspect)) a.type_sel = d->type;
  a.playing = opt.play;
  a.monkey_loaded = a.editor.scene();
  if (opt.monkey > 0 && opt.scene.empty()) {
    std::cerr << "autorvo-gui: --monkey needs a SCENE (it reopens it when the history fills up)\n";
    return 2;
  }
  a.monkey_reopen = opt.scene;
  a.monkey_state = opt.monkey_seed;
  a.monkey_t0 = std::chrono::steady_clock::now();

  if (!glfwInit()) {
    std::cerr << "autorvo-gui: cannot open a display (glfwInit failed; DISPLAY="
              << (std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "unset")
              << "). Headless runs: autorvo run --frames.\n";
    return 77;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  a.window = glfwCreateWindow(opt.width, opt.height, "autorvo-gui", nullptr, nullptr);
  if (!a.window) {
    std::cerr << "autorvo-gui: cannot create a GL 3.3 core window\n";
    glfwTerminate();
    return 77;
  }
  glfwSetWindowPos(a.window, 0, 0);
  glfwMakeContextCurrent(a.window);
  glfwSwapInterval(opt.frames >= 0 || opt.steps_per_frame > 0 ? 0 : 1);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // fixed layout; no imgui.ini next to the user's files
  ImGui::StyleColorsLight();
  ImGui_ImplGlfw_InitForOpenGL(a.window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  std::string err;
  int rc = 0;
  if (!a.renderer.init(&err)) {
    std::cerr << "autorvo-gui: renderer: " << err << "\n";
    rc = 1;
  } else {
    glfwGetFramebufferSize(a.window, &a.fb_w, &a.fb_h);
    a.menu_h = 19.f;
    if (!opt.view.empty()) {
      render::ViewRect v;
      if (std::string e = render::parseViewRect(opt.view, v); !e.empty()) {
        std::cerr << "autorvo-gui: --view: " << e << "\n";
        rc = 2;
      } else {
        a.fitView(v);
      }
    } else {
      a.fitScene();
    }
    while (rc == 0 && !a.frame()) {
    }
    // An export still replaying is cancelled (nothing written); one already writing finishes.
    a.finishExport();
    if (a.monkey_failed) rc = 1;
    a.renderer.shutdown();
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(a.window);
  glfwTerminate();
  return rc;
}

}  // namespace arvo::gui
