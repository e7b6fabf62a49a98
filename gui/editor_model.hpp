// The scene editor's document model: the edited Scene, selection, every edit operation and
// undo/redo. Plain C++ (no GL, GLFW or ImGui): the window code only translates input into these
// calls, and tests/gui drives them without a window.
//
// Undo keeps whole-scene snapshots. Scenes are small (a few hundred agents, kilobytes), a copy is
// microseconds, and a snapshot can never disagree with the edit that made it. Continuous edits
// (a drag, a slider) pass a merge key: consecutive edits with the same key form one undo step.
#pragma once
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/core/scene.hpp"
#include "engine/data/scene_generator.hpp"

namespace arvo::gui {

/// Loads the built-in types and registers every method and parameter (idempotent).
void initialiseRegistry();

/// An empty scene: schema 1, built-in types, default parameters, bounds +-50 m.
Scene emptyScene();

/// World footprint shape of an agent as the scene defines it (tuples in metres).
PlacedShape agentShape(const Scene& scene, const AgentDef& a);
/// Index of the agent's type in scene.types, -1 if unknown.
int typeIndexOf(const Scene& scene, const std::string& type);

/// The angle a scene file gives back for `rad`: files hold degrees, and about one radian double
/// in ten (headings near 100 deg, for example) is degToRad of no double, so it would come back
/// from save + open one ulp off. Edited angles are stored as this value (idempotent).
double fileAngle(double rad);
/// Files hold heading, steering, phi_max and phi_rate_max in degrees: those that changed from
/// `before` become fileAngle values.
void fileAngles(AgentDef& a, const AgentDef& before);
void fileAngles(AgentType& t, const AgentType& before);

/// Largest magnitude of any number in a document (m, m/s, s...). The contact check works in
/// float (Box2D), where 1e39 is already inf, and scene files cannot hold nan or inf (JSON has
/// neither); a Ctrl+clicked ImGui field takes any typed value unclamped ("nan", "1e300").
constexpr double kMaxMagnitude = 1e9;
/// Every number finite and within +-kMaxMagnitude; the editor refuses edits that break this.
bool withinLimits(double v);
bool withinLimits(Vec2 v);
bool withinLimits(const AgentDef& a);
bool withinLimits(const AgentType& t);
bool withinLimits(const Scene& s);

class Editor {
 public:
  Editor();

  // ---- document ----
  const Scene& scene() const { return scene_; }
  const std::string& path() const { return path_; }
  /// True when the scene differs from the last opened/saved state (undo back to it clears it).
  bool dirty() const { return revision_ != saved_revision_; }
  /// Changes with every edit, undo and redo (views rebuild when it changes).
  std::uint64_t revision() const { return revision_; }
  /// Replaces the document with an empty scene (clears history).
  void newScene();
  /// Loads a scene file; throws arvo::InputErrors (file, pointer, message) and keeps the current
  /// document on error, also for a scene with a number beyond the editor's limits (withinLimits).
  void open(const std::string& path);
  /// Replaces the document with `scene` (clears history); `path` may be "".
  void setDocument(Scene scene, const std::string& path);
  /// File > New from generator: the generated scene becomes a new untitled document (fresh
  /// history; unsaved, so Save asks for a path and New/Open/Quit ask first). Throws InputErrors
  /// (naming the option) for a bad request and keeps the current document then.
  void newFromGenerator(const GeneratorRequest& request);
  /// Writes the scene atomically (engine/core/io.hpp writeFileAtomic) to `path` ("" = the current
  /// path). Throws std::runtime_error when there is no path or the write fails, and InputErrors
  /// (every problem, as validate() lists them) without writing when the loader would reject the
  /// scene (agents overlapping or outside the bounds, a broken type...).
  void save(const std::string& path = "");

  // ---- undo / redo ----
  /// Undo steps kept at most; the oldest go first (snapshots are whole scenes).
  static constexpr std::size_t kUndoLimit = 500;
  bool canUndo() const { return !undo_.empty(); }
  std::size_t undoDepth() const { return undo_.size(); }
  bool canRedo() const { return !redo_.empty(); }
  bool undo();
  bool redo();
  std::string undoLabel() const { return undo_.empty() ? "" : undo_.back().label; }
  std::string redoLabel() const { return redo_.empty() ? "" : redo_.back().label; }
  /// Ends the current merge group (call when a drag or a slider is released).
  void endMerge() { merge_key_.clear(); }

  // ---- selection ----
  const std::set<AgentId>& selectedAgents() const { return sel_agents_; }
  int selectedObstacle() const { return sel_obstacle_; }
  void clearSelection();
  void selectAgent(AgentId id, bool additive = false);
  void selectObstacle(int index);
  /// Ctrl+A: every agent (the obstacle selection is dropped).
  void selectAll();
  /// Topmost agent whose shape (or, for tiny shapes, a 0.5 m pick radius) contains `p`; -1 if none.
  AgentId agentAt(Vec2 p, double pick_radius_m = 0.5) const;
  /// Obstacle containing p (or with a vertex within pick radius), -1 if none.
  int obstacleAt(Vec2 p, double pick_radius_m = 0.5) const;
  /// Click selection: agent first, then obstacle; clicking empty ground clears (unless additive).
  void selectAt(Vec2 p, bool additive = false, double pick_radius_m = 0.5);
  /// Every agent whose footprint centre lies in the box (corners in any order).
  void selectBox(Vec2 a, Vec2 b, bool additive = false);
  const AgentDef* findAgent(AgentId id) const;

  // ---- agents (each call is one undo step unless merged) ----
  /// Places a new agent (next free id) and selects it. Goal defaults to 10 m ahead. -1 (nothing
  /// placed) for a position or heading that is not finite.
  AgentId addAgent(const std::string& type, Vec2 position, double heading_rad = 0.0);
  /// Deletes the selected agents (or the selected obstacle). Returns how many were removed.
  int deleteSelected();
  /// Copies the selected agents offset by `offset` (m); the copies become the selection.
  int duplicateSelected(Vec2 offset = {2.0, 2.0});
  /// Moves the selected agents (and their goals when move_goals) by delta; merge key "move".
  void moveSelected(Vec2 delta, bool move_goals = false);
  void setHeading(AgentId id, double heading_rad);
  void setGoal(AgentId id, Vec2 goal);
  /// Generic field edit (type, speed, goal tolerance, preferred speed...). `merge` joins it with
  /// the previous edit of the same key. Returns false if the id is unknown.
  template <class F>
  bool editAgent(AgentId id, const std::string& label, F&& fn, const std::string& merge = "");
  /// Per-agent override of one type field: creates the per-agent type "base#id" the first time.
  template <class F>
  bool editAgentOverride(AgentId id, F&& fn, const std::string& merge = "");
  /// The type combo: the agent takes `type` (a shared type) and its per-agent type, if any, is
  /// dropped, in one undo step. False if the agent or the type is unknown.
  bool setAgentType(AgentId id, const std::string& type);
  /// Drops the agent's per-agent type (back to its base type).
  bool clearAgentOverride(AgentId id);

  // ---- agent types (CTMAT included) ----
  template <class F>
  bool editType(const std::string& name, const std::string& label, F&& fn,
                const std::string& merge = "");
  /// New type copied from `base` under `name`; false if the name exists or the base is unknown.
  bool addType(const std::string& name, const std::string& base);
  bool addTypeCircle(const std::string& type, Circle c);
  /// Removes a circle and every edge using it (indices of later circles shift down).
  bool removeTypeCircle(const std::string& type, int circle);
  bool setTypeCircle(const std::string& type, int circle, Circle c, const std::string& merge = "");
  bool addTypeEdge(const std::string& type, int i, int j);
  bool removeTypeEdge(const std::string& type, int edge);

  // ---- obstacles and world ----
  int addObstacle(Polygon poly);
  bool deleteObstacle(int index);
  bool moveObstacleVertex(int obstacle, int vertex, Vec2 p, const std::string& merge = "vertex");
  bool insertObstacleVertex(int obstacle, int after_vertex, Vec2 p);
  bool removeObstacleVertex(int obstacle, int vertex);  ///< keeps at least 3 vertices
  bool moveObstacle(int obstacle, Vec2 delta);
  bool setBounds(Vec2 min, Vec2 max);
  /// Scene fields (name, seed, dt, duration, method, description).
  template <class F>
  void editScene(const std::string& label, F&& fn, const std::string& merge = "");
  /// Stores parameter values in the scene (one undo step).
  void setSceneParams(const ParamSet& params);
  /// Edit > Start from the simulated state: the agents as `world` has them now (positions,
  /// headings, signed speeds, steering) become the document's, those no longer in the world
  /// (removed at their goals) are dropped, the duration becomes what is left of it (unchanged
  /// when nothing is). One undo step; the selection keeps the agents still there. The document
  /// becomes untitled, so Save asks for a new file instead of overwriting the original.
  void startFromState(const World& world);

  /// Problems that would make the scene unloadable (re-parses the JSON), "" when valid.
  std::string validate() const;

 private:
  struct Entry {
    std::string label;
    Scene scene;
    std::set<AgentId> sel_agents;
    int sel_obstacle;
    std::uint64_t revision;
  };
  /// Records the state before an edit (nothing when merged into the previous entry).
  void checkpoint(const std::string& label, const std::string& merge);
  /// After every edit: per-agent types exist exactly for the agents that use them, after the
  /// shared types and in agent order (as the loader builds them), so save + open is exact.
  void touched();
  AgentDef* agentMut(AgentId id);
  AgentType* typeMut(const std::string& name);
  AgentId nextId() const;
  void pruneSelection();

  Scene scene_;
  std::string path_;
  std::vector<Entry> undo_, redo_;
  std::string merge_key_;
  std::uint64_t revision_ = 0, saved_revision_ = 0, next_revision_ = 1;
  std::set<AgentId> sel_agents_;
  int sel_obstacle_ = -1;
};

// ---- template definitions ----
// Each edit runs on a copy first: a refused value (not finite) leaves the document, the
// history and the redo stack untouched.
template <class F>
bool Editor::editAgent(AgentId id, const std::string& label, F&& fn, const std::string& merge) {
  if (!findAgent(id)) return false;
  AgentDef next = *findAgent(id);
  fn(next);
  next.id = id;  // the id is the key; changing it is not an edit
  fileAngles(next, *findAgent(id));
  if (!withinLimits(next)) return false;
  checkpoint(label, merge.empty() ? "" : merge + "#" + std::to_string(id));
  *agentMut(id) = std::move(next);
  touched();
  return true;
}

template <class F>
bool Editor::editType(const std::string& name, const std::string& label, F&& fn,
                      const std::string& merge) {
  if (!typeMut(name)) return false;
  AgentType next = *typeMut(name);
  fn(next);
  next.name = name;  // the name is the key; rename is not an edit
  fileAngles(next, *typeMut(name));
  if (!withinLimits(next)) return false;
  checkpoint(label, merge.empty() ? "" : merge + "#" + name);
  *typeMut(name) = std::move(next);
  touched();
  return true;
}

template <class F>
bool Editor::editAgentOverride(AgentId id, F&& fn, const std::string& merge) {
  const AgentDef* a = findAgent(id);
  if (!a) return false;
  const std::string base = a->type.substr(0, a->type.find('#'));
  const std::string own = base + "#" + std::to_string(id);
  const AgentType before = typeMut(own) ? *typeMut(own) : *typeMut(a->type);
  AgentType next = before;
  fn(next);
  next.name = own;
  fileAngles(next, before);
  if (!withinLimits(next)) return false;
  checkpoint("override " + own, merge.empty() ? "" : merge + "#" + own);
  if (!typeMut(own)) {
    scene_.types.push_back(std::move(next));
    agentMut(id)->type = own;
  } else {
    *typeMut(own) = std::move(next);
  }
  touched();
  return true;
}

template <class F>
void Editor::editScene(const std::string& label, F&& fn, const std::string& merge) {
  Scene next = scene_;
  fn(next);
  if (!withinLimits(next)) return;
  checkpoint(label, merge);
  scene_ = std::move(next);
  touched();
}

}  // namespace arvo::gui
