#include "gui/editor_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "autorvo/registry.hpp"
#include "engine/core/io.hpp"
#include "engine/data/trajectory_csv.hpp"

namespace arvo::gui {

void initialiseRegistry() {
  registerEngineParams();
  registerAll();
}

Scene emptyScene() {
  initialiseRegistry();
  Scene s;
  s.name = "untitled";
  s.types = builtinTypes();
  s.params = ParamSet::defaults();
  return s;
}

int typeIndexOf(const Scene& scene, const std::string& type) {
  for (std::size_t i = 0; i < scene.types.size(); ++i)
    if (scene.types[i].name == type) return static_cast<int>(i);
  return -1;
}

double fileAngle(double rad) {
  // A file angle is degToRad of some double d; the writer (engine/core/scene.cpp degreesFor) looks for
  // d within 16 ulps of radToDeg(rad), and so does this test.
  const double d = radToDeg(rad);
  double up = d, down = d;
  if (degToRad(d) == rad) return rad;
  for (int i = 0; i < 16; ++i) {
    up = std::nextafter(up, HUGE_VAL);
    down = std::nextafter(down, -HUGE_VAL);
    if (degToRad(up) == rad || degToRad(down) == rad) return rad;
  }
  return degToRad(d);  // a file angle by construction, within an ulp or two of rad
}

void fileAngles(AgentDef& a, const AgentDef& before) {
  if (!(a.heading == before.heading)) a.heading = fileAngle(a.heading);
  if (!(a.steer == before.steer)) a.steer = fileAngle(a.steer);
}

void fileAngles(AgentType& t, const AgentType& before) {
  if (!(t.phi_max == before.phi_max)) t.phi_max = fileAngle(t.phi_max);
  if (!(t.phi_rate_max == before.phi_rate_max)) t.phi_rate_max = fileAngle(t.phi_rate_max);
}

bool withinLimits(double v) { return std::isfinite(v) && std::abs(v) <= kMaxMagnitude; }
bool withinLimits(Vec2 v) { return withinLimits(v.x) && withinLimits(v.y); }

namespace {
bool withinLimits(const Polygon& p) {
  return std::all_of(p.vertices.begin(), p.vertices.end(), [](Vec2 v) { return arvo::gui::withinLimits(v); });
}
}  // namespace

bool withinLimits(const AgentDef& a) {
  for (double v : {a.heading, a.speed, a.steer, a.goal_tolerance, a.preferred_speed})
    if (!withinLimits(v)) return false;
  return withinLimits(a.position) && withinLimits(a.goal);
}

bool withinLimits(const AgentType& t) {
  for (double v : {t.wheelbase, t.width, t.body_x_min, t.body_x_max, t.bounding_radius, t.v_max,
                   t.a_max, t.b_max, t.a_turn_max, t.v_reverse, t.phi_max, t.phi_rate_max})
    if (!withinLimits(v)) return false;
  for (float c : t.color)
    if (!withinLimits(c)) return false;
  for (const Circle& c : t.shape.circles)
    if (!withinLimits(c.c) || !withinLimits(c.r)) return false;
  return true;
}

bool withinLimits(const Scene& s) {
  for (double v : {s.dt, s.control_interval, s.duration})
    if (!withinLimits(v)) return false;
  if (!withinLimits(s.bounds_min) || !withinLimits(s.bounds_max)) return false;
  for (const auto& [name, v] : s.params.values())
    if (!std::isfinite(v)) return false;  // parameters: the table's ranges (ParamSet::set)
  return std::all_of(s.obstacles.begin(), s.obstacles.end(), [](const Polygon& p) { return withinLimits(p); }) &&
         std::all_of(s.types.begin(), s.types.end(), [](const AgentType& t) { return withinLimits(t); }) &&
         std::all_of(s.agents.begin(), s.agents.end(), [](const AgentDef& a) { return withinLimits(a); });
}

PlacedShape agentShape(const Scene& scene, const AgentDef& a) {
  const int ti = typeIndexOf(scene, a.type);
  if (ti < 0) return {};
  const AgentType& t = scene.types[static_cast<std::size_t>(ti)];
  const Pose pose{a.position - rotate(t.footprintCentre(), a.heading), a.heading};
  return placeShape(t.shape, pose);
}

Editor::Editor() { scene_ = emptyScene(); }

void Editor::newScene() { setDocument(emptyScene(), ""); }

void Editor::open(const std::string& path) {
  initialiseRegistry();
  Scene s = loadScene(path, builtinTypes());  // throws InputErrors; document untouched then
  if (!withinLimits(s)) {
    // The loader takes any finite number inside the bounds; a coordinate beyond float range
    // would abort the world's contact check (Box2D) as soon as the editor builds it.
    InputError e;
    e.file = path;
    e.message = "a number is beyond +-" + std::to_string(static_cast<long long>(kMaxMagnitude)) +
                " (the editor's limit: its contact check works in float)";
    throw InputErrors({e});
  }
  setDocument(std::move(s), path);
}

void Editor::setDocument(Scene scene, const std::string& path) {
  scene_ = std::move(scene);
  path_ = path;
  undo_.clear();
  redo_.clear();
  merge_key_.clear();
  revision_ = saved_revision_ = next_revision_++;
  clearSelection();
}

void Editor::newFromGenerator(const GeneratorRequest& request) {
  initialiseRegistry();
  Scene s = generateScene(request).scene;  // throws InputErrors; document untouched then
  s.path.clear();
  setDocument(std::move(s), "");
  saved_revision_ = 0;  // never saved: revisions start at 1
}

void Editor::save(const std::string& path) {
  const std::string target = path.empty() ? path_ : path;
  if (target.empty()) throw std::runtime_error("no file name: use Save As");
  const std::string text = sceneToJson(scene_);
  // Never write a file that would not open again (here or in autorvo run): the loader's
  // errors, every one, go back to the caller and the file stays as it was.
  (void)parseScene(text, target, builtinTypes());
  writeFileAtomic(target, text);
  path_ = target;
  scene_.path = target;
  saved_revision_ = revision_;
  merge_key_.clear();
}

void Editor::checkpoint(const std::string& label, const std::string& merge) {
  redo_.clear();
  if (!merge.empty() && merge == merge_key_ && !undo_.empty()) return;  // same drag/slider
  undo_.push_back({label, scene_, sel_agents_, sel_obstacle_, revision_});
  merge_key_ = merge;
  // History is bounded; the oldest steps go first.
  if (undo_.size() > kUndoLimit) undo_.erase(undo_.begin());
}

void Editor::touched() {
  revision_ = next_revision_++;
  // Per-agent types: dropped when no agent uses them (an agent that left the world in
  // startFromState, for example: a later agent given the same id would inherit its overrides),
  // and ordered like the loader orders them.
  std::map<std::string, std::size_t> owner;
  for (std::size_t i = 0; i < scene_.agents.size(); ++i)
    if (scene_.agents[i].type.find('#') != std::string::npos) owner.emplace(scene_.agents[i].type, i);
  auto own = [](const AgentType& t) { return t.name.find('#') != std::string::npos; };
  scene_.types.erase(std::remove_if(scene_.types.begin(), scene_.types.end(),
                                    [&](const AgentType& t) { return own(t) && !owner.count(t.name); }),
                     scene_.types.end());
  const auto first_own = std::stable_partition(scene_.types.begin(), scene_.types.end(),
                                               [&](const AgentType& t) { return !own(t); });
  std::stable_sort(first_own, scene_.types.end(), [&](const AgentType& a, const AgentType& b) {
    return owner.at(a.name) < owner.at(b.name);
  });
  pruneSelection();
}

bool Editor::undo() {
  if (undo_.empty()) return false;
  Entry e = std::move(undo_.back());
  undo_.pop_back();
  redo_.push_back({e.label, scene_, sel_agents_, sel_obstacle_, revision_});
  scene_ = std::move(e.scene);
  sel_agents_ = e.sel_agents;
  sel_obstacle_ = e.sel_obstacle;
  revision_ = e.revision;
  merge_key_.clear();
  pruneSelection();
  return true;
}

bool Editor::redo() {
  if (redo_.empty()) return false;
  Entry e = std::move(redo_.back());
  redo_.pop_back();
  undo_.push_back({e.label, scene_, sel_agents_, sel_obstacle_, revision_});
  scene_ = std::move(e.scene);
  sel_agents_ = e.sel_agents;
  sel_obstacle_ = e.sel_obstacle;
  revision_ = e.revision;
  merge_key_.clear();
  pruneSelection();
  return true;
}

// ---- selection ----

void Editor::clearSelection() {
  sel_agents_.clear();
  sel_obstacle_ = -1;
}

void Editor::selectAgent(AgentId id, bool additive) {
  if (!additive) clearSelection();
  if (!findAgent(id)) return;
  if (additive && sel_agents_.count(id)) sel_agents_.erase(id);
  else sel_agents_.insert(id);
  sel_obstacle_ = -1;
}

void Editor::selectAll() {
  clearSelection();
  for (const AgentDef& a : scene_.agents) sel_agents_.insert(a.id);
}

void Editor::selectObstacle(int index) {
  clearSelection();
  if (index >= 0 && index < static_cast<int>(scene_.obstacles.size())) sel_obstacle_ = index;
}

AgentId Editor::agentAt(Vec2 p, double pick) const {
  // Last agent first: it is drawn on top.
  for (auto it = scene_.agents.rbegin(); it != scene_.agents.rend(); ++it) {
    if (norm(it->position - p) <= pick) return it->id;
    const PlacedShape s = agentShape(scene_, *it);
    for (const Tuple& t : s.tuples)
      if (signedDistanceToTuple(t, p) <= 0.0) return it->id;
  }
  return -1;
}

int Editor::obstacleAt(Vec2 p, double pick) const {
  for (int i = static_cast<int>(scene_.obstacles.size()) - 1; i >= 0; --i) {
    const Polygon& poly = scene_.obstacles[static_cast<std::size_t>(i)];
    if (pointInPolygon(poly, p)) return i;
    for (const Vec2& v : poly.vertices)
      if (norm(v - p) <= pick) return i;
  }
  return -1;
}

void Editor::selectAt(Vec2 p, bool additive, double pick) {
  const AgentId id = agentAt(p, pick);
  if (id >= 0) return selectAgent(id, additive);
  const int ob = obstacleAt(p, pick);
  if (ob >= 0) return selectObstacle(ob);
  if (!additive) clearSelection();
}

void Editor::selectBox(Vec2 a, Vec2 b, bool additive) {
  if (!additive) clearSelection();
  const Vec2 lo{std::min(a.x, b.x), std::min(a.y, b.y)}, hi{std::max(a.x, b.x), std::max(a.y, b.y)};
  for (const AgentDef& d : scene_.agents)
    if (d.position.x >= lo.x && d.position.x <= hi.x && d.position.y >= lo.y && d.position.y <= hi.y)
      sel_agents_.insert(d.id);
  if (!sel_agents_.empty()) sel_obstacle_ = -1;
}

const AgentDef* Editor::findAgent(AgentId id) const {
  for (const AgentDef& a : scene_.agents)
    if (a.id == id) return &a;
  return nullptr;
}

AgentDef* Editor::agentMut(AgentId id) { return const_cast<AgentDef*>(findAgent(id)); }

AgentType* Editor::typeMut(const std::string& name) {
  const int i = typeIndexOf(scene_, name);
  return i < 0 ? nullptr : &scene_.types[static_cast<std::size_t>(i)];
}

AgentId Editor::nextId() const {
  AgentId next = 0;
  for (const AgentDef& a : scene_.agents) next = std::max(next, a.id + 1);
  return next;
}

void Editor::pruneSelection() {
  for (auto it = sel_agents_.begin(); it != sel_agents_.end();)
    it = findAgent(*it) ? std::next(it) : sel_agents_.erase(it);
  if (sel_obstacle_ >= static_cast<int>(scene_.obstacles.size())) sel_obstacle_ = -1;
}

// ---- agents ----

AgentId Editor::addAgent(const std::string& type, Vec2 position, double heading) {
  if (typeIndexOf(scene_, type) < 0) throw std::invalid_argument("unknown agent type '" + type + "'");
  if (!withinLimits(position) || !withinLimits(heading)) return -1;
  checkpoint("add " + type, "");
  AgentDef a;
  a.id = nextId();
  a.type = type;
  a.position = position;
  a.heading = fileAngle(heading);
  a.goal = position + 10.0 * Vec2{std::cos(heading), std::sin(heading)};
  a.goal_tolerance = 1.0;
  scene_.agents.push_back(a);
  touched();
  selectAgent(a.id);
  return a.id;
}

int Editor::deleteSelected() {
  if (sel_agents_.empty() && sel_obstacle_ >= 0) return deleteObstacle(sel_obstacle_) ? 1 : 0;
  if (sel_agents_.empty()) return 0;
  checkpoint("delete", "");
  const std::size_t before = scene_.agents.size();
  std::set<std::string> dropped_types;
  scene_.agents.erase(std::remove_if(scene_.agents.begin(), scene_.agents.end(),
                                     [&](const AgentDef& a) {
                                       if (!sel_agents_.count(a.id)) return false;
                                       if (a.type.find('#') != std::string::npos)
                                         dropped_types.insert(a.type);
                                       return true;
                                     }),
                      scene_.agents.end());
  // Per-agent types die with their agent.
  scene_.types.erase(std::remove_if(scene_.types.begin(), scene_.types.end(),
                                    [&](const AgentType& t) { return dropped_types.count(t.name) > 0; }),
                     scene_.types.end());
  const int n = static_cast<int>(before - scene_.agents.size());
  sel_agents_.clear();
  touched();
  return n;
}

int Editor::duplicateSelected(Vec2 offset) {
  if (sel_agents_.empty()) return 0;
  for (const AgentDef& a : scene_.agents)
    if (sel_agents_.count(a.id) && (!withinLimits(a.position + offset) || !withinLimits(a.goal + offset))) return 0;
  checkpoint("duplicate", "");
  std::set<AgentId> copies;
  AgentId id = nextId();
  std::vector<AgentDef> added;
  for (const AgentDef& a : scene_.agents) {
    if (!sel_agents_.count(a.id)) continue;
    AgentDef c = a;
    c.id = id++;
    c.position = a.position + offset;
    c.goal = a.goal + offset;
    if (a.type.find('#') != std::string::npos) {
      // The copy gets its own per-agent type.
      AgentType t = *typeMut(a.type);
      t.name = a.type.substr(0, a.type.find('#')) + "#" + std::to_string(c.id);
      c.type = t.name;
      scene_.types.push_back(t);
    }
    added.push_back(c);
    copies.insert(c.id);
  }
  for (AgentDef& c : added) scene_.agents.push_back(c);
  sel_agents_ = copies;
  touched();
  return static_cast<int>(copies.size());
}

void Editor::moveSelected(Vec2 delta, bool move_goals) {
  if (sel_agents_.empty()) return;
  for (const AgentDef& a : scene_.agents)  // far out, a finite step can overflow to inf
    if (sel_agents_.count(a.id) && (!withinLimits(a.position + delta) || (move_goals && !withinLimits(a.goal + delta))))
      return;
  checkpoint("move", "move");
  for (AgentDef& a : scene_.agents)
    if (sel_agents_.count(a.id)) {
      a.position = a.position + delta;
      if (move_goals) a.goal = a.goal + delta;
    }
  touched();
}

void Editor::setHeading(AgentId id, double heading) {
  editAgent(id, "rotate", [&](AgentDef& a) { a.heading = wrapAngle(heading); }, "heading");
}

void Editor::setGoal(AgentId id, Vec2 goal) {
  editAgent(id, "goal", [&](AgentDef& a) { a.goal = goal; }, "goal");
}

bool Editor::setAgentType(AgentId id, const std::string& type) {
  if (!findAgent(id) || type.find('#') != std::string::npos || !typeMut(type)) return false;
  checkpoint("type", "");
  agentMut(id)->type = type;
  touched();  // drops the per-agent type the agent no longer uses
  return true;
}

bool Editor::clearAgentOverride(AgentId id) {
  const AgentDef* a = findAgent(id);
  if (!a || a->type.find('#') == std::string::npos) return false;
  const std::string own = a->type;
  checkpoint("clear overrides", "");
  agentMut(id)->type = own.substr(0, own.find('#'));
  scene_.types.erase(std::remove_if(scene_.types.begin(), scene_.types.end(),
                                    [&](const AgentType& t) { return t.name == own; }),
                     scene_.types.end());
  touched();
  return true;
}

// ---- types ----

bool Editor::addType(const std::string& name, const std::string& base) {
  if (name.empty() || name.find('#') != std::string::npos || typeMut(name) || !typeMut(base))
    return false;
  checkpoint("new type " + name, "");
  AgentType t = *typeMut(base);
  t.name = name;
  // New types go before the per-agent types (the loader's order).
  auto pos = std::find_if(scene_.types.begin(), scene_.types.end(),
                          [](const AgentType& x) { return x.name.find('#') != std::string::npos; });
  scene_.types.insert(pos, t);
  touched();
  return true;
}

bool Editor::addTypeCircle(const std::string& type, Circle c) {
  if (!(c.r > 0.0) || !withinLimits(c.r) || !withinLimits(c.c)) return false;
  return editType(type, "add circle", [&](AgentType& t) { t.shape.circles.push_back(c); });
}

bool Editor::removeTypeCircle(const std::string& type, int circle) {
  AgentType* t = typeMut(type);
  if (!t || circle < 0 || circle >= static_cast<int>(t->shape.circles.size()) ||
      t->shape.circles.size() <= 1)
    return false;
  return editType(type, "remove circle", [&](AgentType& ty) {
    ty.shape.circles.erase(ty.shape.circles.begin() + circle);
    std::vector<std::pair<int, int>> edges;
    for (auto e : ty.shape.edges) {
      if (e.first == circle || e.second == circle) continue;
      if (e.first > circle) --e.first;
      if (e.second > circle) --e.second;
      edges.push_back(e);
    }
    ty.shape.edges = edges;
  });
}

bool Editor::setTypeCircle(const std::string& type, int circle, Circle c, const std::string& merge) {
  AgentType* t = typeMut(type);
  if (!t || circle < 0 || circle >= static_cast<int>(t->shape.circles.size()) || !(c.r > 0.0) ||
      !withinLimits(c.r) || !withinLimits(c.c))
    return false;
  return editType(type, "edit circle", [&](AgentType& ty) { ty.shape.circles[circle] = c; },
                  merge.empty() ? "" : merge + std::to_string(circle));
}

bool Editor::addTypeEdge(const std::string& type, int i, int j) {
  AgentType* t = typeMut(type);
  const int n = t ? static_cast<int>(t->shape.circles.size()) : 0;
  if (!t || i == j || i < 0 || j < 0 || i >= n || j >= n) return false;
  for (auto e : t->shape.edges)
    if ((e.first == i && e.second == j) || (e.first == j && e.second == i)) return false;
  return editType(type, "add edge", [&](AgentType& ty) { ty.shape.edges.emplace_back(i, j); });
}

bool Editor::removeTypeEdge(const std::string& type, int edge) {
  AgentType* t = typeMut(type);
  if (!t || edge < 0 || edge >= static_cast<int>(t->shape.edges.size())) return false;
  return editType(type, "remove edge",
                  [&](AgentType& ty) { ty.shape.edges.erase(ty.shape.edges.begin() + edge); });
}

// ---- obstacles and world ----

int Editor::addObstacle(Polygon poly) {
  if (poly.vertices.size() < 3 || !withinLimits(poly)) return -1;
  checkpoint("add obstacle", "");
  scene_.obstacles.push_back(std::move(poly));
  touched();
  selectObstacle(static_cast<int>(scene_.obstacles.size()) - 1);
  return sel_obstacle_;
}

bool Editor::deleteObstacle(int index) {
  if (index < 0 || index >= static_cast<int>(scene_.obstacles.size())) return false;
  checkpoint("delete obstacle", "");
  scene_.obstacles.erase(scene_.obstacles.begin() + index);
  sel_obstacle_ = -1;
  touched();
  return true;
}

bool Editor::moveObstacleVertex(int ob, int v, Vec2 p, const std::string& merge) {
  if (ob < 0 || ob >= static_cast<int>(scene_.obstacles.size())) return false;
  auto& vs = scene_.obstacles[static_cast<std::size_t>(ob)].vertices;
  if (v < 0 || v >= static_cast<int>(vs.size()) || !withinLimits(p)) return false;
  checkpoint("move vertex", merge.empty() ? "" : merge + std::to_string(ob) + ":" + std::to_string(v));
  scene_.obstacles[static_cast<std::size_t>(ob)].vertices[static_cast<std::size_t>(v)] = p;
  touched();
  return true;
}

bool Editor::insertObstacleVertex(int ob, int after, Vec2 p) {
  if (ob < 0 || ob >= static_cast<int>(scene_.obstacles.size())) return false;
  auto& vs = scene_.obstacles[static_cast<std::size_t>(ob)].vertices;
  if (after < 0 || after >= static_cast<int>(vs.size()) || !withinLimits(p)) return false;
  checkpoint("insert vertex", "");
  auto& w = scene_.obstacles[static_cast<std::size_t>(ob)].vertices;
  w.insert(w.begin() + after + 1, p);
  touched();
  return true;
}

bool Editor::removeObstacleVertex(int ob, int v) {
  if (ob < 0 || ob >= static_cast<int>(scene_.obstacles.size())) return false;
  auto& vs = scene_.obstacles[static_cast<std::size_t>(ob)].vertices;
  if (v < 0 || v >= static_cast<int>(vs.size()) || vs.size() <= 3) return false;
  checkpoint("remove vertex", "");
  auto& w = scene_.obstacles[static_cast<std::size_t>(ob)].vertices;
  w.erase(w.begin() + v);
  touched();
  return true;
}

bool Editor::moveObstacle(int ob, Vec2 delta) {
  if (ob < 0 || ob >= static_cast<int>(scene_.obstacles.size())) return false;
  for (const Vec2& v : scene_.obstacles[static_cast<std::size_t>(ob)].vertices)
    if (!withinLimits(v + delta)) return false;
  checkpoint("move obstacle", "move-obstacle" + std::to_string(ob));
  for (Vec2& v : scene_.obstacles[static_cast<std::size_t>(ob)].vertices) v = v + delta;
  touched();
  return true;
}

bool Editor::setBounds(Vec2 lo, Vec2 hi) {
  if (!(hi.x > lo.x && hi.y > lo.y) || !withinLimits(lo) || !withinLimits(hi)) return false;
  checkpoint("bounds", "bounds");
  scene_.bounds_min = lo;
  scene_.bounds_max = hi;
  touched();
  return true;
}

void Editor::setSceneParams(const ParamSet& params) {
  for (const auto& [name, v] : params.values())
    if (!std::isfinite(v)) return;
  checkpoint("store parameters", "");
  scene_.params = params;
  touched();
}

void Editor::startFromState(const World& world) {
  const double t = world.time();
  const double rest = scene_.duration - t;
  Scene next = sceneFromState(scene_, trajectoryRows(world, 0), rest > 0.0 ? rest : scene_.duration);
  for (AgentDef& a : next.agents) {  // what a file of this state (autorvo scene-from-run) holds
    a.heading = fileAngle(a.heading);
    a.steer = fileAngle(a.steer);
  }
  if (!std::all_of(next.agents.begin(), next.agents.end(), [](const AgentDef& a) { return withinLimits(a); }))
    throw std::invalid_argument("the simulated state is not finite");
  char label[64];
  std::snprintf(label, sizeof label, "start from t = %.2f s", t);
  checkpoint(label, "");
  scene_.agents = next.agents;
  scene_.duration = next.duration;
  for (auto it = sel_agents_.begin(); it != sel_agents_.end();)
    it = findAgent(*it) ? std::next(it) : sel_agents_.erase(it);
  path_.clear();  // a new document: Save must not overwrite the scene it was run from
  touched();
}

std::string Editor::validate() const {
  try {
    (void)parseScene(sceneToJson(scene_), path_.empty() ? "(edited scene)" : path_, builtinTypes());
  } catch (const InputErrors& e) {
    std::string out;
    for (const InputError& err : e.errors()) out += err.format() + "\n";
    return out;
  }
  return "";
}

}  // namespace arvo::gui
