// Importers of public drone trajectory datasets into the simulator's trajectories CSV plus a
// `.meta.json` sidecar (engine/data/tracks.hpp): metres, right-handed frame (image y flipped, headings
// negated), t = frame / fps, types mapped to the built-in agent types. See docs/datasets.md.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/scene.hpp"
#include "engine/data/tracks.hpp"

namespace arvo {

constexpr double kSddFps = 30.0;    ///< Stanford Drone Dataset
constexpr double kCitrFps = 29.97;  ///< CITR (OpenTraj's table; the CITR README gives none)
constexpr double kDutFps = 23.98;   ///< DUT
/// Pedestrian ids keep the dataset's; vehicle ids of CITR and DUT (counted separately there) are
/// offset by this, or by the next multiple of it above the largest pedestrian id.
constexpr AgentId kVehicleIdOffset = 1000;
/// SDD "Bus" becomes a car stretched to this size (m): SDD has no sizes (its boxes are loose).
constexpr double kSddBusLength = 12.0;
constexpr double kSddBusWidth = 2.5;
/// SDD plausibility filter: a step between consecutive frames faster than the type's limit
/// (m/s) is an annotation jump; runs shorter than kSddMinRun samples next to such a step are
/// removed, and removed stretches of at most kSddMaxBridge frames are refilled linearly when the
/// refill itself is plausible.
inline double sddSpeedLimit(const std::string& type) {
  if (type == "pedestrian") return 7.0;
  if (type == "bicycle") return 15.0;
  if (type == "golf_cart") return 12.0;
  return 20.0;
}
constexpr std::size_t kSddMinRun = 5;
constexpr std::int64_t kSddMaxBridge = 15;
/// CITR's EZ-GO cart (README): 1.0 m ahead of and 1.2 m behind the tracked point P_c, 0.6 m to
/// each side, so the footprint centre is 0.1 m behind P_c.
constexpr double kCitrCartLength = 2.2;
constexpr double kCitrCartWidth = 1.2;
constexpr double kCitrCartCentreBehind = 0.1;

struct ImportOptions {
  std::string clip;             ///< CITR/DUT: clip when SRC is the dataset folder ("intersection_07")
  double scale = 0.0;           ///< SDD: metres per pixel; 0 = from estimated_scales.yaml
  bool raw = false;             ///< DUT: raw pixel tracks (trajectories/) instead of the filtered metres
  double smooth_seconds = 0.2;  ///< half window of the smoothed finite differences (s), > 0
};

struct ImportedTracks {
  std::vector<Track> tracks;       ///< ascending id; samples ascending frame
  TracksMeta meta;
  std::vector<std::string> notes;  ///< non-fatal remarks for the user (missing size files, ...)
};

/// SRC: a video folder holding annotations.txt (e.g. sdd/deathCircle/video2) or the file itself.
/// The scale comes from estimated_scales.yaml found next to the scene folders unless given.
ImportedTracks importSdd(const std::string& src, const ImportOptions& options);
/// SRC: the CITR folder (needs options.clip), or a clip's *_traj_{ped,veh}_filtered.csv.
ImportedTracks importCitr(const std::string& src, const ImportOptions& options);
/// SRC: the DUT folder (needs options.clip), or one of a clip's trajectory files.
ImportedTracks importDut(const std::string& src, const ImportOptions& options);
/// Dispatches on "sdd", "citr", "dut"; std::invalid_argument for another name.
ImportedTracks importDataset(const std::string& dataset, const std::string& src,
                             const ImportOptions& options);

/// Writes the CSV (frame,t,id,type,x,y,heading,speed,steer; steer 0) and tracksMetaPath(csv)
/// atomically.
void writeImportedTracks(const ImportedTracks& tracks, const std::string& csv_path);

namespace import_detail {

/// Collects input errors (file:line) and throws them together.
class Errors {
 public:
  void add(const std::string& file, int line, const std::string& message);
  bool full() const { return errors_.size() >= 20; }
  bool empty() const { return errors_.empty(); }
  void throwIfAny();

 private:
  std::vector<InputError> errors_;
};

/// A comma-separated file with a header row.
struct CsvTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;  ///< 1-based line of each row
};
/// Reads `path`; unreadable or empty files and rows whose cell count differs from the header's
/// are errors. The header must equal one of `headers` (alternative spellings).
CsvTable readCsvTable(const std::string& path, const std::vector<std::vector<std::string>>& headers,
                      Errors& errors);
/// Reads a whole file, turning failure into an InputError.
std::string readInputFile(const std::string& path);
/// Strict full-cell parses; on failure they add "column 'name': expected ..., got '...'".
bool parseReal(const std::string& cell, const std::string& column, const std::string& file,
               int line, Errors& errors, double& out);
bool parseInteger(const std::string& cell, const std::string& column, const std::string& file,
                  int line, Errors& errors, long long& out);
/// One number in a text file (the pixel-per-metre ratio files).
double readSingleNumber(const std::string& path);
/// Positions and raw headings in, fillable tracks out: sorts samples, rejects repeated frames.
void finishTracks(std::vector<Track>& tracks, const std::string& file, Errors& errors);
/// The VCI filtered files of CITR and DUT (same authors, same format), converted: y flipped,
/// headings negated, t = frame / fps. Pedestrians get id, vehicles id + offset.
struct VciClip {
  std::string ped_file, veh_file;  ///< "" when absent
};
void readVciFiltered(const VciClip& clip, double fps, const std::string& ped_type,
                     const std::string& veh_type, double veh_centre_behind,
                     ImportedTracks& out, Errors& errors);
/// Vehicle id offset for pedestrian ids up to max_ped_id.
AgentId vehicleIdOffset(long long max_ped_id);
bool isDirectory(const std::string& path);
bool isFile(const std::string& path);

}  // namespace import_detail

}  // namespace arvo
