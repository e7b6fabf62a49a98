// Stanford Drone Dataset importer: annotations.txt (pixel boxes, 30 fps, mostly interpolated
// keyframes) -> metres via OpenTraj's estimated_scales.yaml, velocities by smoothed finite
// differences.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "engine/data/import.hpp"

namespace arvo {

namespace fs = std::filesystem;
using namespace import_detail;

namespace {

[[noreturn]] void failOn(const std::string& file, int line, const std::string& msg) {
  InputError e;
  e.file = file;
  e.line = line;
  e.message = msg;
  throw InputErrors({e});
}

struct LabelMapping {
  const char* label;
  const char* type;
};
// Skaters move like fast pedestrians and have no type of their own; buses become stretched cars.
constexpr LabelMapping kLabels[] = {{"Pedestrian", "pedestrian"}, {"Biker", "bicycle"},
                                    {"Skater", "pedestrian"},     {"Cart", "golf_cart"},
                                    {"Car", "car"},               {"Bus", "car"}};

/// The scale of scene/video in OpenTraj's estimated_scales.yaml: a three-level mapping
/// `scene: / videoN: / scale: m_per_px`. Only that shape is accepted.
double scaleFromYaml(const std::string& file, const std::string& scene, const std::string& video) {
  const std::string text = readInputFile(file);
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  std::vector<std::pair<int, std::string>> stack;  // (indent, key) of the open mappings
  std::map<std::string, double> scales;            // "scene/video" -> scale
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos) continue;
    if (line[indent] == '\t') failOn(file, lineno, "tabs are not allowed for indentation");
    const std::size_t colon = line.find(':', indent);
    if (colon == std::string::npos) failOn(file, lineno, "expected 'key:' or 'key: value'");
    const std::string key = line.substr(indent, colon - indent);
    std::string value = line.substr(colon + 1);
    const std::size_t b = value.find_first_not_of(" \t");
    value = b == std::string::npos ? std::string() : value.substr(b, value.find_last_not_of(" \t") - b + 1);
    while (!stack.empty() && stack.back().first >= static_cast<int>(indent)) stack.pop_back();
    if (value.empty()) {
      stack.emplace_back(static_cast<int>(indent), key);
      continue;
    }
    if (key != "scale") continue;  // "certainty" and anything else
    if (stack.size() != 2) failOn(file, lineno, "expected 'scale' under a scene and a video key");
    Errors errors;
    double s = 0.0;
    if (!parseReal(value, "scale", file, lineno, errors, s) || !(s > 0)) {
      errors.add(file, lineno, "expected a scale > 0 (metres per pixel), got '" + value + "'");
      errors.throwIfAny();
    }
    scales[stack[0].second + "/" + stack[1].second] = s;
  }
  const auto it = scales.find(scene + "/" + video);
  if (it == scales.end())
    failOn(file, 0, "no scale for " + scene + "/" + video + "; give --scale M_PER_PX");
  return it->second;
}

/// Teleports in the annotations (a keyframe box far off, interpolated over several frames):
/// runs of fewer than kSddMinRun samples cut off by steps faster than the type's limit are
/// removed; a removed stretch of at most kSddMaxBridge frames is refilled by linear
/// interpolation when that is plausible, else it stays a gap.
struct GlitchCount {
  std::size_t removed = 0, bridged = 0, tracks = 0;
};

void removeGlitches(Track& t, double limit, GlitchCount& count) {
  const std::vector<TrackSample>& s = t.samples;
  const std::size_t n = s.size();
  if (n < 2) return;
  auto fast = [&](std::size_t a, std::size_t b) {  // b = a + 1, consecutive frames
    return norm(s[b].position - s[a].position) * kSddFps > limit;
  };
  // Runs split at frame gaps and implausible steps; a short run next to an implausible step is a
  // glitch.
  std::vector<bool> keep(n, true);
  std::size_t begin = 0;
  bool any = false;
  while (begin < n) {
    std::size_t end = begin;
    while (end + 1 < n && s[end + 1].frame == s[end].frame + 1 && !fast(end, end + 1)) ++end;
    const bool fast_before = begin > 0 && s[begin].frame == s[begin - 1].frame + 1 && fast(begin - 1, begin);
    const bool fast_after = end + 1 < n && s[end + 1].frame == s[end].frame + 1 && fast(end, end + 1);
    if ((fast_before || fast_after) && end - begin + 1 < kSddMinRun) {
      for (std::size_t i = begin; i <= end; ++i) keep[i] = false;
      any = true;
    }
    begin = end + 1;
  }
  if (!any) return;
  std::vector<TrackSample> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) {
      ++count.removed;
      continue;
    }
    if (!out.empty() && i > 0 && !keep[i - 1]) {
      // Refill the removed stretch between out.back() and s[i] when short and plausible.
      const TrackSample a = out.back();
      const std::int64_t gap = s[i].frame - a.frame;
      // Only a stretch the removed samples covered frame by frame is refilled (not a lost gap).
      std::size_t removed_here = 0;
      for (std::size_t j = i; j > 0 && !keep[j - 1]; --j) ++removed_here;
      const bool was_contiguous = static_cast<std::int64_t>(removed_here) == gap - 1;
      const double speed = norm(s[i].position - a.position) * kSddFps / static_cast<double>(gap);
      if (was_contiguous && gap <= kSddMaxBridge && speed <= limit) {
        for (std::int64_t f = a.frame + 1; f < s[i].frame; ++f) {
          const double w = static_cast<double>(f - a.frame) / static_cast<double>(gap);
          out.push_back({f, static_cast<double>(f) / kSddFps,
                         a.position + (s[i].position - a.position) * w, 0.0, 0.0});
          ++count.bridged;
        }
      }
    }
    out.push_back(s[i]);
  }
  ++count.tracks;
  t.samples = std::move(out);
}

}  // namespace

ImportedTracks importSdd(const std::string& src, const ImportOptions& o) {
  fs::path annotations;
  if (isDirectory(src)) annotations = fs::path(src) / "annotations.txt";
  else annotations = src;
  if (!isFile(annotations.string())) failOn(annotations.string(), 0, "no such file (expected an SDD annotations.txt or its video folder)");
  const fs::path video_dir = fs::absolute(annotations).parent_path();
  const std::string video = video_dir.filename().string();
  const std::string scene = video_dir.parent_path().filename().string();

  ImportedTracks out;
  out.meta.dataset = "sdd";
  out.meta.clip = scene + "/" + video;
  out.meta.fps = kSddFps;
  out.meta.citation =
      "A. Robicquet, A. Sadeghian, A. Alahi, S. Savarese, \"Learning Social Etiquette: Human "
      "Trajectory Understanding in Crowded Scenes\", ECCV 2016";
  out.meta.license = "CC BY-NC-SA 3.0 (attribution, non-commercial, share-alike)";
  double scale = o.scale;
  std::string scale_origin = "--scale";
  if (!(scale > 0)) {
    // OpenTraj layout: SDD/estimated_scales.yaml next to the scene folders.
    std::string yaml;
    for (const fs::path& p : {video_dir.parent_path().parent_path(), video_dir.parent_path(), video_dir})
      if (yaml.empty() && isFile((p / "estimated_scales.yaml").string()))
        yaml = (p / "estimated_scales.yaml").string();
    if (yaml.empty())
      failOn(annotations.string(), 0,
             "no estimated_scales.yaml two folders up (OpenTraj layout); give --scale M_PER_PX");
    scale = scaleFromYaml(yaml, scene, video);
    scale_origin = yaml;
    out.meta.sources.push_back(yaml);
  }
  out.meta.sources.push_back(annotations.string());
  char scale_text[64];
  std::snprintf(scale_text, sizeof scale_text, "%.10g", scale);
  out.meta.transform = std::string("box centre in pixels * ") + scale_text + " m/px (" + scale_origin +
                       "), y negated (image y points down); rows with lost = 1 dropped; heading and "
                       "speed from smoothed finite differences; t = frame / 30";

  const std::string file = annotations.string();
  const std::string text = readInputFile(file);
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  Errors errors;
  std::map<long long, Track> tracks;
  std::map<long long, std::string> labels;
  std::map<long long, int> label_lines;
  while (std::getline(in, line) && !errors.full()) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream cells(line);
    std::vector<std::string> c;
    for (std::string cell; cells >> cell;) c.push_back(cell);
    if (c.empty()) continue;
    if (c.size() != 10) {
      errors.add(file, lineno, "expected 10 space-separated fields (track_id xmin ymin xmax ymax "
                               "frame lost occluded generated \"label\"), found " +
                                   std::to_string(c.size()));
      continue;
    }
    long long id = 0, frame = 0, lost = 0, occluded = 0, generated = 0;
    double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
    bool ok = parseInteger(c[0], "track_id", file, lineno, errors, id);
    ok = parseReal(c[1], "xmin", file, lineno, errors, xmin) && ok;
    ok = parseReal(c[2], "ymin", file, lineno, errors, ymin) && ok;
    ok = parseReal(c[3], "xmax", file, lineno, errors, xmax) && ok;
    ok = parseReal(c[4], "ymax", file, lineno, errors, ymax) && ok;
    ok = parseInteger(c[5], "frame", file, lineno, errors, frame) && ok;
    ok = parseInteger(c[6], "lost", file, lineno, errors, lost) && ok;
    ok = parseInteger(c[7], "occluded", file, lineno, errors, occluded) && ok;
    ok = parseInteger(c[8], "generated", file, lineno, errors, generated) && ok;
    if (!ok) continue;
    for (auto [name, v] : {std::pair<const char*, long long>{"lost", lost}, {"occluded", occluded},
                           {"generated", generated}})
      if (v != 0 && v != 1) {
        errors.add(file, lineno, std::string("field '") + name + "': expected 0 or 1, got " + std::to_string(v));
        ok = false;
      }
    if (id < 0) {
      errors.add(file, lineno, "field 'track_id': expected an id >= 0, got " + c[0]);
      ok = false;
    }
    if (xmax < xmin || ymax < ymin) {
      errors.add(file, lineno, "box with xmax < xmin or ymax < ymin");
      ok = false;
    }
    std::string label = c[9];
    if (label.size() >= 2 && label.front() == '"' && label.back() == '"')
      label = label.substr(1, label.size() - 2);
    const LabelMapping* mapping = nullptr;
    for (const LabelMapping& m : kLabels)
      if (label == m.label) mapping = &m;
    if (!mapping) {
      std::string known;
      for (const LabelMapping& m : kLabels) known += std::string(known.empty() ? "" : ", ") + m.label;
      errors.add(file, lineno, "unknown label '" + label + "' (expected one of " + known + ")");
      ok = false;
    }
    if (!ok) continue;
    const auto [lit, fresh] = labels.emplace(id, label);
    if (fresh) {
      label_lines[id] = lineno;
    } else if (lit->second != label) {
      errors.add(file, lineno, "track " + std::to_string(id) + " changes label from '" + lit->second +
                                   "' (line " + std::to_string(label_lines[id]) + ") to '" + label + "'");
      continue;
    }
    if (lost) continue;  // outside the view: no position
    Track& t = tracks[id];
    t.id = id;
    t.type = mapping->type;
    const Vec2 centre{0.5 * (xmin + xmax) * scale, -0.5 * (ymin + ymax) * scale};
    t.samples.push_back({frame, static_cast<double>(frame) / kSddFps, centre, 0.0, 0.0});
  }
  errors.throwIfAny();
  std::vector<Track> list;
  for (auto& [id, t] : tracks) list.push_back(std::move(t));
  finishTracks(list, file, errors);
  errors.throwIfAny();
  GlitchCount glitches;
  for (Track& t : list) removeGlitches(t, sddSpeedLimit(t.type), glitches);
  list.erase(std::remove_if(list.begin(), list.end(), [](const Track& t) { return t.samples.empty(); }),
             list.end());
  const int half_window = std::max(1, static_cast<int>(std::lround(o.smooth_seconds * kSddFps)));
  for (Track& t : list) {
    fillHeadingAndSpeed(t, kSddFps, half_window, kHeadingHoldSpeed);
    TrackAgentInfo info;
    info.id = t.id;
    info.type = t.type;
    info.label = labels[t.id];
    info.source_id = std::to_string(t.id);
    if (info.label == "Bus") {
      info.length = kSddBusLength;
      info.width = kSddBusWidth;
      info.size_source = "assumed bus size (SDD boxes are not agent sizes)";
    }
    out.meta.agents.push_back(info);
  }
  if (glitches.removed)
    out.notes.push_back(std::to_string(glitches.removed) + " sample(s) of " +
                        std::to_string(glitches.tracks) +
                        " track(s) removed as annotation jumps faster than the type's limit (" +
                        std::to_string(glitches.bridged) + " refilled by linear interpolation)");
  const std::size_t lost_only = labels.size() - list.size();
  if (lost_only)
    out.notes.push_back(std::to_string(lost_only) + " track(s) have no usable rows (only lost or removed ones) and were skipped");
  out.tracks = std::move(list);
  return out;
}

}  // namespace arvo
