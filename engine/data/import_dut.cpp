// DUT importer: filtered files (metres, Kalman velocities, car heading and speed) by default,
// raw pixel tracks with --raw; car sizes from the raw corner points in both cases.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "engine/core/statistics.hpp"
#include "engine/data/import.hpp"

namespace arvo {

namespace fs = std::filesystem;
using namespace import_detail;

namespace {

struct DutFiles {
  std::string clip;
  std::string ped_filtered, veh_filtered, ped_raw, veh_raw, ratio;  ///< "" when absent
  bool raw = false;
};

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

[[noreturn]] void failOn(const std::string& file, const std::string& msg) {
  InputError e;
  e.file = file;
  e.message = msg;
  throw InputErrors({e});
}

DutFiles findDutClip(const std::string& src, const ImportOptions& o) {
  DutFiles f;
  f.raw = o.raw;
  fs::path root;
  if (isFile(src)) {
    const std::string name = fs::path(src).filename().string();
    for (const char* suffix : {"_traj_ped_filtered.csv", "_traj_veh_filtered.csv"})
      if (f.clip.empty() && endsWith(name, suffix)) f.clip = name.substr(0, name.size() - std::string(suffix).size());
    for (const char* suffix : {"_traj_ped.csv", "_traj_veh.csv"})
      if (f.clip.empty() && endsWith(name, suffix)) {
        f.clip = name.substr(0, name.size() - std::string(suffix).size());
        f.raw = true;  // a raw file given: import the raw tracks
      }
    if (f.clip.empty())
      failOn(src, "expected a DUT file named <clip>_traj_{ped,veh}_filtered.csv or <clip>_traj_{ped,veh}.csv");
    root = fs::path(src).parent_path().parent_path();
  } else if (isDirectory(src)) {
    root = src;
    if (o.clip.empty()) {
      std::vector<std::string> clips;
      std::error_code ec;
      const fs::path dir = root / "trajectories_filtered";
      if (isDirectory(dir.string()))
        for (const auto& e : fs::directory_iterator(dir, ec)) {
          const std::string n = e.path().filename().string();
          if (endsWith(n, "_traj_ped_filtered.csv"))
            clips.push_back(n.substr(0, n.size() - std::string("_traj_ped_filtered.csv").size()));
        }
      std::sort(clips.begin(), clips.end());
      std::string found;
      for (const std::string& c : clips) found += (found.empty() ? "" : ", ") + c;
      failOn(src, "a DUT folder needs --clip" + (found.empty() ? std::string() : " (found: " + found + ")"));
    }
    f.clip = o.clip;
  } else {
    failOn(src, "no such file or folder");
  }
  auto have = [](const fs::path& p) { return isFile(p.string()) ? p.string() : std::string(); };
  f.ped_filtered = have(root / "trajectories_filtered" / (f.clip + "_traj_ped_filtered.csv"));
  f.veh_filtered = have(root / "trajectories_filtered" / (f.clip + "_traj_veh_filtered.csv"));
  f.ped_raw = have(root / "trajectories" / (f.clip + "_traj_ped.csv"));
  f.veh_raw = have(root / "trajectories" / (f.clip + "_traj_veh.csv"));
  f.ratio = have(root / "ratios" / (f.clip + "_ratio_pixel2meter.txt"));
  if (f.raw ? (f.ped_raw.empty() && f.veh_raw.empty())
            : (f.ped_filtered.empty() && f.veh_filtered.empty()))
    failOn(src, std::string("no ") + (f.raw ? "raw" : "filtered") + " trajectory files of clip '" +
                    f.clip + "' (expected " + (f.raw ? "trajectories/" : "trajectories_filtered/") +
                    f.clip + (f.raw ? "_traj_ped.csv" : "_traj_ped_filtered.csv") + ")");
  if (f.raw && f.ratio.empty())
    failOn(src, "raw DUT tracks are in pixels and need ratios/" + f.clip + "_ratio_pixel2meter.txt");
  return f;
}

struct RawVehRow {
  long long id = 0;
  std::int64_t frame = 0;
  Vec2 centre;           ///< m, right-handed
  double heading = 0.0;  ///< rad, rear-mid -> front-mid of the corner marks
  double length = 0.0, width = 0.0;  ///< m, from the corner marks
};

std::vector<RawVehRow> readRawVehicles(const std::string& file, double px_per_m, Errors& errors) {
  const CsvTable t = readCsvTable(file,
                                  {{"id", "x_c", "y_c", "x_fl", "y_fl", "x_fr", "y_fr", "x_rr",
                                    "y_rr", "x_rl", "y_rl", "frame", "label"}},
                                  errors);
  std::vector<RawVehRow> rows;
  for (std::size_t r = 0; r < t.rows.size() && !errors.full(); ++r) {
    const auto& c = t.rows[r];
    const int line = t.lines[r];
    long long id = 0, frame = 0;
    double v[10] = {};
    bool ok = parseInteger(c[0], "id", file, line, errors, id);
    for (int k = 0; k < 10; ++k) ok = parseReal(c[1 + k], t.header[1 + k], file, line, errors, v[k]) && ok;
    ok = parseInteger(c[11], "frame", file, line, errors, frame) && ok;
    if (c[12] != "veh") {
      errors.add(file, line, "column 'label': expected 'veh', got '" + c[12] + "'");
      ok = false;
    }
    if (ok && id < 0) {
      errors.add(file, line, "column 'id': expected an id >= 0, got " + c[0]);
      ok = false;
    }
    if (!ok) continue;
    // Pixels -> metres with y flipped (image y points down).
    auto m = [&](int k) { return Vec2{v[k] / px_per_m, -v[k + 1] / px_per_m}; };
    const Vec2 fl = m(2), fr = m(4), rr = m(6), rl = m(8);
    const Vec2 front = (fl + fr) * 0.5, rear = (rr + rl) * 0.5;
    const Vec2 left = (fl + rl) * 0.5, right = (fr + rr) * 0.5;
    RawVehRow row;
    row.id = id;
    row.frame = frame;
    row.centre = m(0);
    row.heading = angleOf(front - rear);
    row.length = norm(front - rear);
    row.width = norm(left - right);
    if (!(row.length > 0 && row.width > 0)) {
      errors.add(file, line, "corner points coincide: no length or width");
      continue;
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

ImportedTracks importDut(const std::string& src, const ImportOptions& o) {
  const DutFiles f = findDutClip(src, o);
  ImportedTracks out;
  out.meta.dataset = "dut";
  out.meta.clip = f.clip;
  out.meta.fps = kDutFps;
  out.meta.citation =
      "D. Yang, L. Li, K. Redmill, U. Ozguner, \"Top-view Trajectories: A Pedestrian Dataset of "
      "Vehicle-Crowd Interaction from Controlled Experiments and Crowded Campus\", IEEE "
      "Intelligent Vehicles Symposium (IV) 2019, arXiv:1902.00487";
  out.meta.license =
      "no license file; the authors ask for a citation of the paper (all rights reserved by "
      "default: do not redistribute the data)";
  Errors errors;
  const double px_per_m = f.ratio.empty() ? 0.0 : readSingleNumber(f.ratio);
  if (!f.ratio.empty()) out.meta.sources.push_back(f.ratio);

  std::vector<RawVehRow> raw_veh;
  if (!f.veh_raw.empty() && px_per_m > 0) {
    raw_veh = readRawVehicles(f.veh_raw, px_per_m, errors);
    errors.throwIfAny();
  }

  if (!f.raw) {
    out.meta.transform =
        "filtered files are in metres: x = x_est, y = -y_est (image y points down); heading = "
        "-psi_est (cars), direction of (vx_est, -vy_est) (pedestrians); car sizes from the raw "
        "corner points / pixels-per-metre ratio; t = frame / 23.98";
    VciClip clip{f.ped_filtered, f.veh_filtered};
    readVciFiltered(clip, kDutFps, "pedestrian", "car", 0.0, out, errors);
    errors.throwIfAny();
    if (!raw_veh.empty()) out.meta.sources.push_back(f.veh_raw);
  } else {
    out.meta.transform =
        "raw files are in pixels: x = x / ratio, y = -y / ratio (image y points down), ratio = "
        "pixels per metre; pedestrian heading and speed from smoothed finite differences; car "
        "heading from the corner points (rear -> front), car speed = smoothed velocity along it; "
        "t = frame / 23.98";
    std::map<long long, Track> peds;
    long long max_ped_id = -1;
    if (!f.ped_raw.empty()) {
      const CsvTable t = readCsvTable(f.ped_raw, {{"id", "x", "y", "frame", "label"}}, errors);
      out.meta.sources.push_back(f.ped_raw);
      for (std::size_t r = 0; r < t.rows.size() && !errors.full(); ++r) {
        const auto& c = t.rows[r];
        const int line = t.lines[r];
        long long id = 0, frame = 0;
        double x = 0, y = 0;
        bool ok = parseInteger(c[0], "id", t.file, line, errors, id);
        ok = parseReal(c[1], "x", t.file, line, errors, x) && ok;
        ok = parseReal(c[2], "y", t.file, line, errors, y) && ok;
        ok = parseInteger(c[3], "frame", t.file, line, errors, frame) && ok;
        if (c[4] != "ped") {
          errors.add(t.file, line, "column 'label': expected 'ped', got '" + c[4] + "'");
          ok = false;
        }
        if (ok && id < 0) {
          errors.add(t.file, line, "column 'id': expected an id >= 0, got " + c[0]);
          ok = false;
        }
        if (!ok) continue;
        max_ped_id = std::max(max_ped_id, id);
        Track& track = peds[id];
        track.id = id;
        track.type = "pedestrian";
        track.samples.push_back({frame, static_cast<double>(frame) / kDutFps,
                                 {x / px_per_m, -y / px_per_m}, 0.0, 0.0});
      }
    }
    std::vector<Track> ped_tracks;
    for (auto& [id, t] : peds) ped_tracks.push_back(std::move(t));
    finishTracks(ped_tracks, f.ped_raw, errors);
    errors.throwIfAny();
    const int half_window = std::max(1, static_cast<int>(std::lround(o.smooth_seconds * kDutFps)));
    for (Track& t : ped_tracks) {
      fillHeadingAndSpeed(t, kDutFps, half_window, kHeadingHoldSpeed);
      TrackAgentInfo info;
      info.id = t.id;
      info.type = t.type;
      info.label = "ped";
      info.source_id = "ped " + std::to_string(t.id);
      out.meta.agents.push_back(info);
      out.tracks.push_back(std::move(t));
    }
    const AgentId offset = vehicleIdOffset(max_ped_id);
    std::map<long long, Track> vehs;
    for (const RawVehRow& r : raw_veh) {
      Track& track = vehs[r.id];
      track.id = offset + r.id;
      track.type = "car";
      track.samples.push_back({r.frame, static_cast<double>(r.frame) / kDutFps, r.centre, r.heading, 0.0});
    }
    if (!raw_veh.empty()) out.meta.sources.push_back(f.veh_raw);
    std::vector<Track> veh_tracks;
    for (auto& [id, t] : vehs) veh_tracks.push_back(std::move(t));
    finishTracks(veh_tracks, f.veh_raw, errors);
    errors.throwIfAny();
    for (Track& t : veh_tracks) {
      const std::vector<Vec2> v = smoothedVelocities(t, kDutFps, half_window);
      for (std::size_t i = 0; i < v.size(); ++i)
        t.samples[i].speed = dot(v[i], unitFromAngle(t.samples[i].heading));
      TrackAgentInfo info;
      info.id = t.id;
      info.type = t.type;
      info.label = "veh";
      info.source_id = "veh " + std::to_string(t.id - offset);
      out.meta.agents.push_back(info);
      out.tracks.push_back(std::move(t));
    }
  }

  // Car sizes: per-vehicle medians over the raw corner points (tracking marks on the car, so
  // the widths are lower bounds).
  std::map<long long, std::pair<std::vector<double>, std::vector<double>>> sizes;
  for (const RawVehRow& r : raw_veh) {
    sizes[r.id].first.push_back(r.length);
    sizes[r.id].second.push_back(r.width);
  }
  for (TrackAgentInfo& a : out.meta.agents) {
    if (a.label != "veh") continue;
    const long long source = std::stoll(a.source_id.substr(4));
    const auto it = sizes.find(source);
    if (it == sizes.end()) {
      out.notes.push_back("vehicle " + std::to_string(a.id) + " (" + a.source_id +
                          "): no raw corner points, car type default size");
      continue;
    }
    a.length = median(it->second.first);
    a.width = median(it->second.second);
    a.size_source = "median over the raw corner points (" + f.veh_raw + ")";
  }
  if (f.veh_raw.empty() || f.ratio.empty())
    out.notes.push_back("no raw vehicle file or ratio file: cars get the car type's default size");
  return out;
}

}  // namespace arvo
