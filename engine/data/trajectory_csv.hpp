// The trajectories CSV the simulator writes and the dataset importers produce:
// header `frame,t,id,type,x,y,heading,speed,steer[,behaviour]`; x, y = footprint centre (m),
// heading and steer in radians, speed in m/s, t in seconds.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/scene.hpp"
#include "engine/core/world.hpp"

namespace arvo {

struct TrajectoryRow {
  std::int64_t frame = 0;
  double t = 0.0;        ///< s
  AgentId id = 0;
  std::string type;
  double x = 0.0, y = 0.0;  ///< footprint centre (m)
  double heading = 0.0;     ///< rad
  double speed = 0.0;       ///< m/s
  double steer = 0.0;       ///< rad (0 for pedestrians and holonomic agents)
  std::string behaviour;    ///< optional column: ahead|left|right|wait|none; "" when absent
};

/// Largest |x| and |y| the reader accepts (m): far beyond any scene, small enough that positions
/// keep sub-micrometre resolution and the bounds arithmetic of scene-from-tracks stays exact.
constexpr double kMaxTrajectoryCoordinate = 1e6;

/// The header line without a newline.
std::string trajectoryCsvHeader(bool with_behaviour);
/// One row per agent of the world's current state, in id order (behaviour included).
std::vector<TrajectoryRow> trajectoryRows(const World& world, std::int64_t frame);
/// Appends one row per agent of the world's current state to `out`.
void appendTrajectoryRows(const World& world, std::int64_t frame, bool with_behaviour,
                          std::string& out);
/// Formats one row (no newline).
std::string formatTrajectoryRow(const TrajectoryRow& row, bool with_behaviour);
/// Parses a whole CSV; throws InputErrors (engine/core/scene.hpp) naming the file and line. Ids must be
/// >= 0 and |x|, |y| <= kMaxTrajectoryCoordinate.
std::vector<TrajectoryRow> parseTrajectoryCsv(const std::string& text, const std::string& file);
std::vector<TrajectoryRow> loadTrajectoryCsv(const std::string& path);

/// The scene `original` started from recorded agent states (the rows of one frame, e.g.
/// trajectoryRows() or a frame of a run's CSV): each row's agent keeps its id, type, goal,
/// tolerance and preferred speed from `original` and takes the row's position, heading, signed
/// speed and steering; obstacles, types, parameters, method, seed and time steps stay; agents
/// without a row are left out; the duration becomes `duration` (s, > 0). Throws
/// std::invalid_argument naming a row's agent id that `original` does not have or that has two
/// rows.
/// Used by `autorvo scene-from-run` and the editor's Edit > Start from the simulated state.
Scene sceneFromState(const Scene& original, const std::vector<TrajectoryRow>& rows,
                     double duration);

}  // namespace arvo
