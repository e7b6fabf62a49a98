#include "gui/monkey_check.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

namespace arvo::gui {

namespace {

bool same(double a, double b) {
  std::uint64_t x, y;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}
bool same(Vec2 a, Vec2 b) { return same(a.x, b.x) && same(a.y, b.y); }
std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

std::string sceneDifference(const Scene& a, const Scene& b) {
  if (a.schema_version != b.schema_version || a.name != b.name || a.description != b.description ||
      a.seed != b.seed || a.method != b.method)
    return "name, description, seed, method or schema";
  if (!same(a.dt, b.dt) || !same(a.control_interval, b.control_interval) || !same(a.duration, b.duration))
    return "dt, control interval or duration";
  if (!same(a.bounds_min, b.bounds_min) || !same(a.bounds_max, b.bounds_max)) return "bounds";
  if (!(a.params == b.params)) return "params";
  if (a.obstacles.size() != b.obstacles.size()) return "obstacle count";
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    const auto &va = a.obstacles[i].vertices, &vb = b.obstacles[i].vertices;
    if (va.size() != vb.size()) return "obstacle " + std::to_string(i) + " vertex count";
    for (std::size_t k = 0; k < va.size(); ++k)
      if (!same(va[k], vb[k])) return "obstacle " + std::to_string(i) + " vertex " + std::to_string(k);
  }
  if (a.types.size() != b.types.size()) return "type count";
  for (std::size_t i = 0; i < a.types.size(); ++i) {
    const AgentType &s = a.types[i], &t = b.types[i];
    const std::string who = "type " + s.name + ": ";
    if (s.name != t.name) return who + "name " + t.name;
    if (s.motion != t.motion || s.type_code != t.type_code || s.color != t.color)
      return who + "motion, type code or colour";
    if (s.shape.edges != t.shape.edges || s.shape.circles.size() != t.shape.circles.size())
      return who + "shape";
    const std::pair<const char*, double AgentType::*> fields[] = {
        {"wheelbase", &AgentType::wheelbase}, {"width", &AgentType::width},
        {"body_x_min", &AgentType::body_x_min}, {"body_x_max", &AgentType::body_x_max},
        {"bounding_radius", &AgentType::bounding_radius}, {"v_max", &AgentType::v_max},
        {"a_max", &AgentType::a_max}, {"b_max", &AgentType::b_max},
        {"a_turn_max", &AgentType::a_turn_max}, {"v_reverse", &AgentType::v_reverse},
        {"phi_max", &AgentType::phi_max},
        {"phi_rate_max", &AgentType::phi_rate_max}};
    for (const auto& [name, m] : fields)
      if (!same(s.*m, t.*m)) return who + name + " " + num(s.*m) + " vs " + num(t.*m);
    for (std::size_t k = 0; k < s.shape.circles.size(); ++k)
      if (!same(s.shape.circles[k].c, t.shape.circles[k].c) || !same(s.shape.circles[k].r, t.shape.circles[k].r))
        return who + "circle " + std::to_string(k);
  }
  if (a.agents.size() != b.agents.size()) return "agent count";
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    const AgentDef &s = a.agents[i], &t = b.agents[i];
    const std::string who = "agent " + std::to_string(s.id) + ": ";
    if (s.id != t.id || s.type != t.type) return who + "id or type";
    if (!same(s.position, t.position)) return who + "position";
    if (!same(s.goal, t.goal)) return who + "goal";
    const std::pair<const char*, double AgentDef::*> fields[] = {
        {"heading", &AgentDef::heading}, {"speed", &AgentDef::speed}, {"steer", &AgentDef::steer},
        {"goal_tolerance", &AgentDef::goal_tolerance}, {"preferred_speed", &AgentDef::preferred_speed}};
    for (const auto& [name, m] : fields)
      if (!same(s.*m, t.*m)) return who + name + " " + num(s.*m) + " vs " + num(t.*m);
  }
  return "";
}

IdentityCheck checkIdentities(const Editor& editor, const Scene& loaded, const std::string& scratch) {
  IdentityCheck out;
  auto fail = [&](std::string why) {
    if (out.error.empty()) out.error = std::move(why);
    return out;
  };
  const std::string now = sceneToJson(editor.scene());
  Editor copy = editor;
  std::error_code ec;
  std::filesystem::remove(scratch, ec);
  const std::string problems = editor.validate();
  std::string why;
  try {
    copy.save(scratch);
    out.saved = true;
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (out.saved) {
    if (!problems.empty()) return fail("Save wrote a scene the loader rejects: " + problems);
    Editor back;
    try {
      back.open(scratch);
    } catch (const std::exception& e) {
      return fail(std::string("the saved scene does not open: ") + e.what());
    }
    if (sceneToJson(back.scene()) != now) return fail("save + open changed the scene (JSON)");
    if (const std::string d = sceneDifference(back.scene(), editor.scene()); !d.empty())
      return fail("save + open changed the scene: " + d);
    if (back.dirty() || back.canUndo()) return fail("a freshly opened scene is dirty or has history");
  } else {
    if (problems.empty()) return fail("Save refused a valid scene: " + why);
    if (std::filesystem::exists(scratch, ec)) return fail("a refused Save left a file behind");
  }
  while (copy.undo()) ++out.undo_steps;
  const std::string steps = " (" + std::to_string(out.undo_steps) + " steps)";
  if (sceneToJson(copy.scene()) != sceneToJson(loaded))
    return fail("undo all" + steps + " does not give back the scene as loaded (JSON)");
  if (const std::string d = sceneDifference(copy.scene(), loaded); !d.empty())
    return fail("undo all" + steps + " does not give back the scene as loaded: " + d);
  if (copy.selectedObstacle() >= static_cast<int>(copy.scene().obstacles.size()))
    return fail("undo all left a stale obstacle selection");
  for (int i = 0; i < out.undo_steps; ++i)
    if (!copy.redo()) return fail("redo ran out after " + std::to_string(i) + " of" + steps);
  if (const std::string d = sceneDifference(copy.scene(), editor.scene()); !d.empty())
    return fail("redo all does not return to the current scene: " + d);
  if (copy.canRedo() != editor.canRedo()) return fail("undo all + redo all changed the redo stack");
  for (AgentId id : editor.selectedAgents())
    if (!editor.findAgent(id)) return fail("the selection holds deleted agent " + std::to_string(id));
  if (editor.selectedObstacle() >= static_cast<int>(editor.scene().obstacles.size()))
    return fail("the selection holds a deleted obstacle");
  return out;
}

}  // namespace arvo::gui
