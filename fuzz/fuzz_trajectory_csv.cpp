// Trajectories CSV reader plus the grouping that `scene-from-tracks` runs on its rows: either
// rows/tracks or InputErrors.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_common.hpp"

#include "engine/core/scene.hpp"
#include "engine/data/tracks.hpp"
#include "engine/data/trajectory_csv.hpp"

extern "C" int AUTORVO_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const std::vector<arvo::TrajectoryRow> rows = arvo::parseTrajectoryCsv(text, "fuzz.csv");
    (void)arvo::groupTracks(rows, "fuzz.csv");
    // Rows written back in the simulator's format must load again.
    const bool with_behaviour = text.find(",behaviour") != std::string::npos;
    std::string csv = arvo::trajectoryCsvHeader(with_behaviour) + "\n";
    for (const arvo::TrajectoryRow& r : rows) csv += arvo::formatTrajectoryRow(r, with_behaviour) + "\n";
    try {
      (void)arvo::parseTrajectoryCsv(csv, "fuzz-roundtrip.csv");
    } catch (const arvo::InputErrors& e) {
      fuzz::fail("parsed rows do not load again after formatTrajectoryRow", e);
    }
  } catch (const arvo::InputErrors& e) {
    for (const arvo::InputError& err : e.errors()) (void)err.format();
  }
  return 0;
}
