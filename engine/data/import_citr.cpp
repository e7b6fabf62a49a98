// CITR importer, plus what all importers share: strict CSV reading with file:line errors, the
// reader of the VCI "filtered" files (CITR and DUT come from the same authors in the same
// format), the dispatcher and the writer.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "engine/data/import.hpp"
#include "engine/core/io.hpp"
#include "engine/data/trajectory_csv.hpp"

namespace arvo {

namespace fs = std::filesystem;

namespace import_detail {

void Errors::add(const std::string& file, int line, const std::string& message) {
  if (full()) return;
  InputError e;
  e.file = file;
  e.line = line;
  e.message = message;
  errors_.push_back(std::move(e));
}

void Errors::throwIfAny() {
  if (!errors_.empty()) throw InputErrors(std::move(errors_));
}

bool isDirectory(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

bool isFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string readInputFile(const std::string& path) {
  try {
    if (isDirectory(path)) throw std::runtime_error(path + ": is a folder, expected a file");
    return readFile(path);
  } catch (const std::exception& e) {
    InputError err;
    err.file = path;
    err.message = e.what();
    throw InputErrors({err});
  }
}

namespace {
std::vector<std::string> splitComma(const std::string& line) {
  std::vector<std::string> cells(1);
  for (char c : line) {
    if (c == ',') cells.emplace_back();
    else cells.back() += c;
  }
  for (std::string& c : cells) {  // tolerate spaces around cells
    const auto b = c.find_first_not_of(" \t");
    const auto e = c.find_last_not_of(" \t");
    c = b == std::string::npos ? std::string() : c.substr(b, e - b + 1);
  }
  return cells;
}

std::string joinComma(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? "," : "") + cells[i];
  return out;
}
}  // namespace

CsvTable readCsvTable(const std::string& path, const std::vector<std::vector<std::string>>& headers,
                      Errors& errors) {
  CsvTable table;
  table.file = path;
  const std::string text = readInputFile(path);
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> cells = splitComma(line);
    if (!have_header) {
      if (std::find(headers.begin(), headers.end(), cells) == headers.end()) {
        errors.add(path, lineno, "expected the header '" + joinComma(headers.front()) +
                                     "', found '" + line + "'");
        return table;
      }
      table.header = cells;
      have_header = true;
      continue;
    }
    if (cells.size() != table.header.size()) {
      errors.add(path, lineno, "expected " + std::to_string(table.header.size()) +
                                   " columns, found " + std::to_string(cells.size()));
      if (errors.full()) return table;
      continue;
    }
    table.rows.push_back(std::move(cells));
    table.lines.push_back(lineno);
  }
  if (!have_header) errors.add(path, std::max(1, lineno), "empty file: expected a header");
  return table;
}

bool parseReal(const std::string& cell, const std::string& column, const std::string& file,
               int line, Errors& errors, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(cell.c_str(), &end);
  const bool overflow = errno == ERANGE && std::fabs(v) > 1.0;
  if (cell.empty() || end != cell.c_str() + cell.size() || overflow || !std::isfinite(v)) {
    errors.add(file, line, "column '" + column + "': expected a finite number, got '" + cell + "'");
    return false;
  }
  out = v;
  return true;
}

bool parseInteger(const std::string& cell, const std::string& column, const std::string& file,
                  int line, Errors& errors, long long& out) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(cell.c_str(), &end, 10);
  if (cell.empty() || end != cell.c_str() + cell.size() || errno == ERANGE) {
    errors.add(file, line, "column '" + column + "': expected an integer, got '" + cell + "'");
    return false;
  }
  out = v;
  return true;
}

double readSingleNumber(const std::string& path) {
  const std::string text = readInputFile(path);
  std::istringstream in(text);
  std::string token, extra;
  Errors errors;
  double v = 0.0;
  if (!(in >> token)) {
    errors.add(path, 1, "expected one number, found nothing");
  } else if (parseReal(token, "value", path, 1, errors, v) && !(v > 0)) {
    errors.add(path, 1, "expected a number > 0, got '" + token + "'");
  } else if (in >> extra) {
    errors.add(path, 1, "expected one number, found more text: '" + extra + "'");
  }
  errors.throwIfAny();
  return v;
}

void finishTracks(std::vector<Track>& tracks, const std::string& file, Errors& errors) {
  std::sort(tracks.begin(), tracks.end(), [](const Track& a, const Track& b) { return a.id < b.id; });
  for (Track& t : tracks) {
    std::stable_sort(t.samples.begin(), t.samples.end(),
                     [](const TrackSample& a, const TrackSample& b) { return a.frame < b.frame; });
    for (std::size_t i = 1; i < t.samples.size(); ++i)
      if (t.samples[i].frame == t.samples[i - 1].frame)
        errors.add(file, 0, "agent " + std::to_string(t.id) + ": two rows for frame " +
                                std::to_string(t.samples[i].frame));
    // The trajectories CSV this becomes must load again (engine/data/trajectory_csv.hpp).
    for (const TrackSample& s : t.samples) {
      if (errors.full()) break;
      const Vec2 p = s.position;
      if (!(std::fabs(p.x) <= kMaxTrajectoryCoordinate && std::fabs(p.y) <= kMaxTrajectoryCoordinate)) {
        char msg[160];
        std::snprintf(msg, sizeof msg, "agent %lld at frame %lld: position (%.6g, %.6g) m is beyond +-%g m",
                      static_cast<long long>(t.id), static_cast<long long>(s.frame), p.x, p.y,
                      kMaxTrajectoryCoordinate);
        errors.add(file, 0, msg);
      }
    }
  }
}

AgentId vehicleIdOffset(long long max_ped_id) {
  if (max_ped_id < kVehicleIdOffset) return kVehicleIdOffset;
  return (max_ped_id / kVehicleIdOffset + 1) * kVehicleIdOffset;
}

namespace {

/// Holds the headings of slow samples (see kHeadingHoldSpeed) given per-sample velocities
/// stored as (heading, |v|).
void holdSlowHeadings(Track& t) {
  std::vector<Vec2> v(t.samples.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = unitFromAngle(t.samples[i].heading) * t.samples[i].speed;
  std::vector<double> heading, speed;
  headingsFromVelocities(v, kHeadingHoldSpeed, heading, speed);
  for (std::size_t i = 0; i < v.size(); ++i) t.samples[i].heading = heading[i];
}

}  // namespace

void readVciFiltered(const VciClip& clip, double fps, const std::string& ped_type,
                     const std::string& veh_type, double veh_centre_behind, ImportedTracks& out,
                     Errors& errors) {
  std::map<long long, Track> peds, vehs;
  long long max_ped_id = -1;
  auto rowLabel = [&](const CsvTable& t, std::size_t r, const std::string& expected) {
    if (t.rows[r][2] == expected) return true;
    errors.add(t.file, t.lines[r], "column 'label': expected '" + expected + "', got '" +
                                       t.rows[r][2] + "'");
    return false;
  };
  if (!clip.ped_file.empty()) {
    const CsvTable t = readCsvTable(
        clip.ped_file,
        {{"id", "frame", "label", "x_est", "y_est", "vx_est", "vy_est"},
         {"id", "frame", "label", "x_est", "y_est", "xv_est", "yv_est"}},  // README spelling
        errors);
    out.meta.sources.push_back(clip.ped_file);
    for (std::size_t r = 0; r < t.rows.size() && !errors.full(); ++r) {
      const auto& c = t.rows[r];
      const int line = t.lines[r];
      long long id = 0, frame = 0;
      double x = 0, y = 0, vx = 0, vy = 0;
      bool ok = parseInteger(c[0], "id", t.file, line, errors, id);
      ok = parseInteger(c[1], "frame", t.file, line, errors, frame) && ok;
      ok = rowLabel(t, r, "ped") && ok;
      ok = parseReal(c[3], t.header[3], t.file, line, errors, x) && ok;
      ok = parseReal(c[4], t.header[4], t.file, line, errors, y) && ok;
      ok = parseReal(c[5], t.header[5], t.file, line, errors, vx) && ok;
      ok = parseReal(c[6], t.header[6], t.file, line, errors, vy) && ok;
      if (ok && id < 0) {
        errors.add(t.file, line, "column 'id': expected an id >= 0, got " + c[0]);
        ok = false;
      }
      if (!ok) continue;
      max_ped_id = std::max(max_ped_id, id);
      Track& track = peds[id];
      track.id = id;
      track.type = ped_type;
      // Image axes (y down) -> right-handed: flip y and the y velocity.
      const Vec2 v{vx, -vy};
      track.samples.push_back({frame, static_cast<double>(frame) / fps, {x, -y}, angleOf(v), norm(v)});
    }
  }
  const AgentId offset = vehicleIdOffset(max_ped_id);
  if (!clip.veh_file.empty()) {
    const CsvTable t = readCsvTable(
        clip.veh_file, {{"id", "frame", "label", "x_est", "y_est", "psi_est", "vel_est"}}, errors);
    out.meta.sources.push_back(clip.veh_file);
    for (std::size_t r = 0; r < t.rows.size() && !errors.full(); ++r) {
      const auto& c = t.rows[r];
      const int line = t.lines[r];
      long long id = 0, frame = 0;
      double x = 0, y = 0, psi = 0, vel = 0;
      bool ok = parseInteger(c[0], "id", t.file, line, errors, id);
      ok = parseInteger(c[1], "frame", t.file, line, errors, frame) && ok;
      ok = rowLabel(t, r, "veh") && ok;
      ok = parseReal(c[3], "x_est", t.file, line, errors, x) && ok;
      ok = parseReal(c[4], "y_est", t.file, line, errors, y) && ok;
      ok = parseReal(c[5], "psi_est", t.file, line, errors, psi) && ok;
      ok = parseReal(c[6], "vel_est", t.file, line, errors, vel) && ok;
      if (ok && id < 0) {
        errors.add(t.file, line, "column 'id': expected an id >= 0, got " + c[0]);
        ok = false;
      }
      if (!ok) continue;
      Track& track = vehs[id];
      track.id = offset + id;
      track.type = veh_type;
      const double heading = wrapAngle(-psi);
      const Vec2 tracked{x, -y};
      const Vec2 centre = tracked - unitFromAngle(heading) * veh_centre_behind;
      // vel_est is the signed longitudinal speed; kept as is (velocity = speed * heading).
      track.samples.push_back({frame, static_cast<double>(frame) / fps, centre, heading, vel});
    }
  }
  std::vector<Track> ped_tracks, veh_tracks;
  for (auto& [id, t] : peds) ped_tracks.push_back(std::move(t));
  for (auto& [id, t] : vehs) veh_tracks.push_back(std::move(t));
  finishTracks(ped_tracks, clip.ped_file, errors);
  finishTracks(veh_tracks, clip.veh_file, errors);
  for (Track& t : ped_tracks) {
    holdSlowHeadings(t);
    TrackAgentInfo info;
    info.id = t.id;
    info.type = t.type;
    info.label = "ped";
    info.source_id = "ped " + std::to_string(t.id);
    out.meta.agents.push_back(info);
    out.tracks.push_back(std::move(t));
  }
  for (Track& t : veh_tracks) {
    TrackAgentInfo info;
    info.id = t.id;
    info.type = t.type;
    info.label = "veh";
    info.source_id = "veh " + std::to_string(t.id - offset);
    out.meta.agents.push_back(info);
    out.tracks.push_back(std::move(t));
  }
}

}  // namespace import_detail

using namespace import_detail;

namespace {

const char* kVciCitation =
    "D. Yang, L. Li, K. Redmill, U. Ozguner, \"Top-view Trajectories: A Pedestrian Dataset of "
    "Vehicle-Crowd Interaction from Controlled Experiments and Crowded Campus\", IEEE Intelligent "
    "Vehicles Symposium (IV) 2019, arXiv:1902.00487";
const char* kVciLicense =
    "no license file; the authors ask for a citation of the paper (all rights reserved by "
    "default: do not redistribute the data)";

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Finds {clip}_traj_{ped,veh}_filtered.csv of a CITR clip.
VciClip findCitrClip(const std::string& src, const ImportOptions& o, std::string& clip_name) {
  const std::string ped_suffix = "_traj_ped_filtered.csv", veh_suffix = "_traj_veh_filtered.csv";
  auto failOn = [](const std::string& file, const std::string& msg) {
    InputError e;
    e.file = file;
    e.message = msg;
    throw InputErrors({e});
  };
  fs::path dir;
  std::string clip;
  if (isFile(src)) {
    const std::string name = fs::path(src).filename().string();
    if (endsWith(name, ped_suffix)) clip = name.substr(0, name.size() - ped_suffix.size());
    else if (endsWith(name, veh_suffix)) clip = name.substr(0, name.size() - veh_suffix.size());
    else failOn(src, "expected a CITR file named <clip>" + ped_suffix + " or <clip>" + veh_suffix);
    dir = fs::path(src).parent_path();
  } else if (isDirectory(src)) {
    if (o.clip.empty()) {
      std::string found;
      const fs::path root = fs::path(src) / "trajectories_filtered";
      std::vector<std::string> clips;
      std::error_code ec;
      if (isDirectory(root.string()))
        for (const auto& group : fs::directory_iterator(root, ec))
          if (group.is_directory())
            for (const auto& f : fs::directory_iterator(group.path(), ec)) {
              const std::string n = f.path().filename().string();
              if (endsWith(n, ped_suffix))
                clips.push_back(group.path().filename().string() + "/" +
                                n.substr(0, n.size() - ped_suffix.size()));
            }
      std::sort(clips.begin(), clips.end());
      for (const std::string& c : clips) found += (found.empty() ? "" : ", ") + c;
      failOn(src, "a CITR folder needs --clip" + (found.empty() ? std::string() : " (found: " + found + ")"));
    }
    const std::string want = o.clip;
    const std::size_t slash = want.rfind('/');
    clip = slash == std::string::npos ? want : want.substr(slash + 1);
    const std::string group = slash == std::string::npos ? "" : want.substr(0, slash);
    std::vector<fs::path> candidates;
    const fs::path root = fs::path(src) / "trajectories_filtered";
    std::error_code ec;
    if (!group.empty()) {
      candidates.push_back(root / group);
    } else if (isDirectory(root.string())) {
      for (const auto& g : fs::directory_iterator(root, ec))
        if (g.is_directory()) candidates.push_back(g.path());
      std::sort(candidates.begin(), candidates.end());
    }
    candidates.push_back(fs::path(src));  // a group folder given directly
    for (const fs::path& c : candidates)
      if (isFile((c / (clip + ped_suffix)).string()) || isFile((c / (clip + veh_suffix)).string())) {
        dir = c;
        break;
      }
    if (dir.empty()) failOn(src, "no CITR clip '" + want + "' (expected trajectories_filtered/<group>/" +
                                     clip + ped_suffix + ")");
  } else {
    failOn(src, "no such file or folder");
  }
  VciClip out;
  const fs::path ped = dir / (clip + ped_suffix), veh = dir / (clip + veh_suffix);
  if (isFile(ped.string())) out.ped_file = ped.string();
  if (isFile(veh.string())) out.veh_file = veh.string();
  const std::string group = dir.filename().string();
  clip_name = (group.rfind("vci_", 0) == 0 || group.rfind("p2p", 0) == 0) ? group + "/" + clip : clip;
  return out;
}

}  // namespace

ImportedTracks importCitr(const std::string& src, const ImportOptions& o) {
  ImportedTracks out;
  std::string clip_name;
  const VciClip clip = findCitrClip(src, o, clip_name);
  out.meta.dataset = "citr";
  out.meta.clip = clip_name;
  out.meta.fps = kCitrFps;
  out.meta.transform =
      "filtered files are in metres: x = x_est, y = -y_est (image y points down); heading = "
      "-psi_est (cart), direction of (vx_est, -vy_est) (pedestrians); cart centre = P_c - 0.1 m "
      "along the heading; t = frame / 29.97";
  out.meta.citation = kVciCitation;
  out.meta.license = kVciLicense;
  Errors errors;
  readVciFiltered(clip, kCitrFps, "pedestrian", "golf_cart", kCitrCartCentreBehind, out, errors);
  errors.throwIfAny();
  for (TrackAgentInfo& a : out.meta.agents)
    if (a.label == "veh") {
      a.length = kCitrCartLength;
      a.width = kCitrCartWidth;
      a.size_source = "CITR README: EZ-GO cart, 1.0 m ahead of and 1.2 m behind P_c, 0.6 m to each side";
    }
  if (clip.veh_file.empty()) out.notes.push_back("no vehicle file for this clip: pedestrians only");
  return out;
}

ImportedTracks importDataset(const std::string& dataset, const std::string& src,
                             const ImportOptions& o) {
  if (!(o.smooth_seconds > 0)) throw std::invalid_argument("--smooth must be > 0");
  if (dataset == "sdd") return importSdd(src, o);
  if (dataset == "citr") return importCitr(src, o);
  if (dataset == "dut") return importDut(src, o);
  throw std::invalid_argument("unknown dataset '" + dataset + "' (expected sdd, citr or dut)");
}

void writeImportedTracks(const ImportedTracks& tracks, const std::string& csv_path) {
  std::string csv = trajectoryCsvHeader(false) + "\n";
  for (const TrajectoryRow& r : tracksToRows(tracks.tracks)) {
    csv += formatTrajectoryRow(r, false);
    csv += '\n';
  }
  writeFileAtomic(csv_path, csv);
  writeFileAtomic(tracksMetaPath(csv_path), tracksMetaToJson(tracks.meta));
}

}  // namespace arvo
