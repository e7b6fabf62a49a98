#include "engine/data/tracks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "engine/core/geometry.hpp"
#include "engine/core/io.hpp"

namespace arvo {

namespace {

using Json = nlohmann::ordered_json;

// Start poses must be separated by at least this (m): stricter than the loader's 1e-9 m so the
// JSON round trip of headings (degrees) cannot turn a touching pair into an overlap.
constexpr double kStartSeparation = 1e-6;
constexpr double kShrinkStep = 0.05;
constexpr double kInf = std::numeric_limits<double>::infinity();

InputError metaError(const std::string& file, const std::string& pointer, const std::string& msg) {
  InputError e;
  e.file = file;
  e.pointer = pointer;
  e.message = msg;
  return e;
}

std::string endsWithReplaced(const std::string& path, const std::string& suffix,
                             const std::string& replacement) {
  if (path.size() >= suffix.size() &&
      path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0)
    return path.substr(0, path.size() - suffix.size()) + replacement;
  return path + replacement;
}

Json pointJson(Vec2 p) { return Json::array({p.x, p.y}); }

}  // namespace

const TrackAgentInfo* TracksMeta::find(AgentId id) const {
  const auto it = std::lower_bound(agents.begin(), agents.end(), id,
                                   [](const TrackAgentInfo& a, AgentId v) { return a.id < v; });
  return it != agents.end() && it->id == id ? &*it : nullptr;
}

std::string tracksMetaPath(const std::string& csv_path) {
  return endsWithReplaced(csv_path, ".csv", ".meta.json");
}

std::string windowSidecarPath(const std::string& scene_path) {
  return endsWithReplaced(scene_path, ".json", ".window.json");
}

std::string tracksMetaToJson(const TracksMeta& meta) {
  Json j;
  j["format"] = "autorvo-tracks-meta";
  j["version"] = 1;
  j["dataset"] = meta.dataset;
  j["clip"] = meta.clip;
  j["sources"] = meta.sources;
  j["fps"] = meta.fps;
  j["transform"] = meta.transform;
  j["citation"] = meta.citation;
  j["license"] = meta.license;
  Json agents = Json::array();
  for (const TrackAgentInfo& a : meta.agents) {
    Json o;
    o["id"] = a.id;
    o["type"] = a.type;
    o["label"] = a.label;
    o["source_id"] = a.source_id;
    if (a.length > 0 && a.width > 0) {
      o["length"] = a.length;
      o["width"] = a.width;
      o["size_source"] = a.size_source;
    }
    agents.push_back(o);
  }
  j["agents"] = agents;
  return j.dump(1) + "\n";
}

TracksMeta parseTracksMeta(const std::string& text, const std::string& file) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputErrors({metaError(file, "", std::string("JSON syntax error: ") + e.what())});
  }
  std::vector<InputError> errors;
  TracksMeta meta;
  auto fail = [&](const std::string& ptr, const std::string& msg) {
    errors.push_back(metaError(file, ptr, msg));
  };
  if (!j.is_object()) throw InputErrors({metaError(file, "", "expected a JSON object")});
  if (!j.contains("format") || j["format"] != "autorvo-tracks-meta")
    fail("/format", "expected \"autorvo-tracks-meta\"");
  auto str = [&](const Json& o, const char* key, const std::string& ptr, std::string& out) {
    if (!o.contains(key)) return;
    if (o[key].is_string()) out = o[key].get<std::string>();
    else fail(ptr + "/" + key, "expected a string");
  };
  auto num = [&](const Json& o, const char* key, const std::string& ptr, double& out) {
    if (!o.contains(key)) return;
    if (o[key].is_number() && std::isfinite(o[key].get<double>()) && o[key].get<double>() >= 0)
      out = o[key].get<double>();
    else fail(ptr + "/" + key, "expected a finite number >= 0");
  };
  str(j, "dataset", "", meta.dataset);
  str(j, "clip", "", meta.clip);
  str(j, "transform", "", meta.transform);
  str(j, "citation", "", meta.citation);
  str(j, "license", "", meta.license);
  num(j, "fps", "", meta.fps);
  if (j.contains("sources")) {
    if (j["sources"].is_array()) {
      for (std::size_t i = 0; i < j["sources"].size(); ++i) {
        if (j["sources"][i].is_string()) meta.sources.push_back(j["sources"][i].get<std::string>());
        else fail("/sources/" + std::to_string(i), "expected a string");
      }
    } else {
      fail("/sources", "expected an array of strings");
    }
  }
  if (j.contains("agents")) {
    if (!j["agents"].is_array()) {
      fail("/agents", "expected an array");
    } else {
      for (std::size_t i = 0; i < j["agents"].size(); ++i) {
        const Json& a = j["agents"][i];
        const std::string p = "/agents/" + std::to_string(i);
        if (!a.is_object()) {
          fail(p, "expected an object");
          continue;
        }
        TrackAgentInfo info;
        if (a.contains("id") && a["id"].is_number_integer()) info.id = a["id"].get<AgentId>();
        else fail(p + "/id", "expected an integer id");
        str(a, "type", p, info.type);
        str(a, "label", p, info.label);
        str(a, "source_id", p, info.source_id);
        str(a, "size_source", p, info.size_source);
        num(a, "length", p, info.length);
        num(a, "width", p, info.width);
        meta.agents.push_back(info);
      }
    }
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));
  std::sort(meta.agents.begin(), meta.agents.end(),
            [](const TrackAgentInfo& a, const TrackAgentInfo& b) { return a.id < b.id; });
  return meta;
}

TracksMeta loadTracksMeta(const std::string& path) {
  std::string text;
  try {
    text = readFile(path);
  } catch (const std::exception& e) {
    throw InputErrors({metaError(path, "", e.what())});
  }
  return parseTracksMeta(text, path);
}

long Track::indexOf(std::int64_t frame) const {
  const auto it = std::lower_bound(samples.begin(), samples.end(), frame,
                                   [](const TrackSample& s, std::int64_t f) { return s.frame < f; });
  return it != samples.end() && it->frame == frame ? static_cast<long>(it - samples.begin()) : -1;
}

std::size_t Track::runEnd(std::size_t i) const {
  while (i + 1 < samples.size() && samples[i + 1].frame == samples[i].frame + 1) ++i;
  return i;
}

std::vector<Track> groupTracks(const std::vector<TrajectoryRow>& rows, const std::string& file) {
  std::map<AgentId, Track> by_id;
  std::vector<InputError> errors;
  auto fail = [&](const std::string& msg) {
    if (errors.size() < 20) errors.push_back(metaError(file, "", msg));
  };
  for (const TrajectoryRow& r : rows) {
    Track& t = by_id[r.id];
    if (t.samples.empty()) {
      t.id = r.id;
      t.type = r.type;
    } else if (t.type != r.type) {
      fail("agent " + std::to_string(r.id) + " at frame " + std::to_string(r.frame) +
           ": type changes from '" + t.type + "' to '" + r.type + "'");
    }
    t.samples.push_back({r.frame, r.t, {r.x, r.y}, r.heading, r.speed});
  }
  std::vector<Track> out;
  out.reserve(by_id.size());
  for (auto& [id, t] : by_id) {
    std::stable_sort(t.samples.begin(), t.samples.end(),
                     [](const TrackSample& a, const TrackSample& b) { return a.frame < b.frame; });
    for (std::size_t i = 1; i < t.samples.size(); ++i)
      if (t.samples[i].frame == t.samples[i - 1].frame)
        fail("agent " + std::to_string(id) + ": two rows for frame " +
             std::to_string(t.samples[i].frame));
    out.push_back(std::move(t));
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));
  return out;
}

std::vector<TrajectoryRow> tracksToRows(const std::vector<Track>& tracks) {
  std::vector<TrajectoryRow> rows;
  for (const Track& t : tracks)
    for (const TrackSample& s : t.samples) {
      TrajectoryRow r;
      r.frame = s.frame;
      r.t = s.t;
      r.id = t.id;
      r.type = t.type;
      r.x = s.position.x;
      r.y = s.position.y;
      r.heading = s.heading;
      r.speed = s.speed;
      rows.push_back(std::move(r));
    }
  std::stable_sort(rows.begin(), rows.end(), [](const TrajectoryRow& a, const TrajectoryRow& b) {
    return a.frame != b.frame ? a.frame < b.frame : a.id < b.id;
  });
  return rows;
}

std::vector<Vec2> smoothedVelocities(const Track& track, double fps, int half_window) {
  const std::vector<TrackSample>& s = track.samples;
  std::vector<Vec2> v(s.size());
  const long k = std::max(1, half_window);
  std::size_t run_begin = 0;
  while (run_begin < s.size()) {
    const std::size_t run_end = track.runEnd(run_begin);
    for (std::size_t i = run_begin; i <= run_end; ++i) {
      const std::size_t lo = static_cast<std::size_t>(
          std::max<long>(static_cast<long>(run_begin), static_cast<long>(i) - k));
      const std::size_t hi = std::min<std::size_t>(run_end, i + static_cast<std::size_t>(k));
      if (hi == lo) continue;  // run of one sample: no motion can be measured
      // Least-squares slope of position against frame (frames relative to sample i).
      const double n = static_cast<double>(hi - lo + 1);
      double mean_f = 0.0;
      Vec2 mean_p;
      for (std::size_t j = lo; j <= hi; ++j) {
        mean_f += static_cast<double>(s[j].frame - s[i].frame);
        mean_p += s[j].position;
      }
      mean_f /= n;
      mean_p = mean_p / n;
      double sff = 0.0;
      Vec2 sfp;
      for (std::size_t j = lo; j <= hi; ++j) {
        const double df = static_cast<double>(s[j].frame - s[i].frame) - mean_f;
        sff += df * df;
        sfp += (s[j].position - mean_p) * df;
      }
      v[i] = sfp * (fps / sff);
    }
    run_begin = run_end + 1;
  }
  return v;
}

void headingsFromVelocities(const std::vector<Vec2>& velocity, double hold_below,
                            std::vector<double>& heading, std::vector<double>& speed) {
  const std::size_t n = velocity.size();
  heading.assign(n, 0.0);
  speed.assign(n, 0.0);
  long first_fast = -1;
  for (std::size_t i = 0; i < n; ++i) {
    speed[i] = norm(velocity[i]);
    if (speed[i] >= hold_below) {
      heading[i] = angleOf(velocity[i]);
      if (first_fast < 0) first_fast = static_cast<long>(i);
    } else if (i > 0) {
      heading[i] = heading[i - 1];
    }
  }
  if (first_fast > 0)
    for (long i = 0; i < first_fast; ++i) heading[static_cast<std::size_t>(i)] =
        heading[static_cast<std::size_t>(first_fast)];
}

void fillHeadingAndSpeed(Track& track, double fps, int half_window, double hold_below) {
  const std::vector<Vec2> v = smoothedVelocities(track, fps, half_window);
  std::vector<double> heading, speed;
  headingsFromVelocities(v, hold_below, heading, speed);
  for (std::size_t i = 0; i < track.samples.size(); ++i) {
    track.samples[i].heading = heading[i];
    track.samples[i].speed = speed[i];
  }
}

double inferFps(const std::vector<Track>& tracks) {
  std::vector<double> ratios;
  for (const Track& t : tracks)
    for (std::size_t i = 1; i < t.samples.size(); ++i) {
      const double dt = t.samples[i].t - t.samples[i - 1].t;
      if (dt > 0) ratios.push_back(static_cast<double>(t.samples[i].frame - t.samples[i - 1].frame) / dt);
    }
  if (ratios.empty()) return 0.0;
  std::nth_element(ratios.begin(), ratios.begin() + static_cast<long>(ratios.size() / 2), ratios.end());
  return ratios[ratios.size() / 2];
}

AgentType scaledType(const AgentType& type, double length, double width) {
  const double sx = length / type.length();
  const double sy = width / type.width;
  const double sr = std::min(sx, sy);
  AgentType t = type;
  for (Circle& c : t.shape.circles) {
    c.c = {c.c.x * sx, c.c.y * sy};
    c.r *= sr;
  }
  t.wheelbase = type.wheelbase * sx;
  t.body_x_min = type.body_x_min * sx;
  t.body_x_max = type.body_x_max * sx;
  t.width = width;
  const Vec2 centre = t.footprintCentre();
  double radius = std::hypot(0.5 * t.length(), 0.5 * t.width);
  for (const Circle& c : t.shape.circles) radius = std::max(radius, norm(c.c - centre) + c.r);
  t.bounding_radius = radius;
  return t;
}

namespace {

struct Candidate {
  WindowAgent agent;
  AgentType type;        ///< effective type (data size applied), name = base type
  bool has_override = false;
};

PlacedShape placeAt(const AgentType& t, Vec2 centre, double heading) {
  const Vec2 origin = centre - rotate(t.footprintCentre(), heading);
  return placeShape(t.shape, Pose{origin, heading});
}

bool separated(const PlacedShape& a, const PlacedShape& b) {
  if (norm(a.bound.c - b.bound.c) > a.bound.r + b.bound.r + kStartSeparation) return true;
  return shapeSeparation(a, b) >= kStartSeparation;
}

std::string formatShort(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

Vec2 carriedGoal(Vec2 before, double t_before, Vec2 last, double t_last, double gap) {
  if (!(t_last > t_before)) return last;
  return last + (last - before) * (gap / (t_last - t_before));
}

MotionHistory motionHistory(const Track& t, std::size_t i, double seconds, double fps,
                            const AgentType& type) {
  // Positions only, and only samples up to i: the speed and heading columns may come from
  // centred differences that see a few frames ahead.
  MotionHistory h;
  if (!(seconds > 0.0) || !(fps > 0.0) || i >= t.samples.size()) return h;
  const std::int64_t now = t.samples[i].frame;
  const auto span = static_cast<std::int64_t>(std::lround(seconds * fps));
  std::size_t first = i;
  double path = 0.0;
  while (first > 0 && t.samples[first - 1].frame >= now - span) {
    path += norm(t.samples[first].position - t.samples[first - 1].position);
    --first;
  }
  const double elapsed = static_cast<double>(now - t.samples[first].frame) / fps;
  if (elapsed > 0.0 && path / elapsed >= kHistoryMovingSpeed)
    h.preferred_speed = std::min(path / elapsed, type.v_max);
  if (type.motion != MotionModel::Car || !(type.wheelbase > 0.0)) return h;
  // Yaw rate: direction of the last half of the steering span against the half before it.
  const auto half = std::max<std::int64_t>(1, std::lround(0.5 * kSteerYawSeconds * fps));
  auto at = [&](std::int64_t frame) -> const TrackSample* {
    for (std::size_t j = i + 1; j-- > first;)
      if (t.samples[j].frame == frame) return &t.samples[j];
    return nullptr;
  };
  const TrackSample* s0 = at(now - 2 * half);
  const TrackSample* s1 = at(now - half);
  const TrackSample& s2 = t.samples[i];
  if (s0 == nullptr || s1 == nullptr) return h;
  const double dt = static_cast<double>(half) / fps;
  const Vec2 d1 = s1->position - s0->position, d2 = s2.position - s1->position;
  const double v = norm(d2) / dt;
  if (norm(d1) / dt < kSteerMinSpeed || v < kSteerMinSpeed) return h;
  const double yaw_rate = wrapAngle(angleOf(d2) - angleOf(d1)) / dt;
  h.steer = std::clamp(std::atan(type.wheelbase * yaw_rate / v), -type.phi_max, type.phi_max);
  return h;
}

SceneWindow sceneFromTracks(const std::vector<Track>& tracks, const TracksMeta* meta,
                            const WindowOptions& o, const std::vector<AgentType>& base_types,
                            const std::string& tracks_file) {
  if (o.frames < 2) throw std::invalid_argument("--frames must be at least 2");
  if (o.goal_after < 1) throw std::invalid_argument("--goal-after must be at least 1");
  if (!(o.margin >= 0)) throw std::invalid_argument("--margin must be >= 0");
  if (!(o.goal_tolerance > 0)) throw std::invalid_argument("--goal-tolerance must be > 0");
  if (!(o.min_scale > 0 && o.min_scale <= 1)) throw std::invalid_argument("--min-scale must be in (0, 1]");
  if (!(o.smooth_seconds > 0)) throw std::invalid_argument("--smooth must be > 0");

  std::int64_t first = 0, last = 0;
  bool any = false;
  for (const Track& t : tracks)
    if (!t.samples.empty()) {
      first = any ? std::min(first, t.samples.front().frame) : t.samples.front().frame;
      last = any ? std::max(last, t.samples.back().frame) : t.samples.back().frame;
      any = true;
    }
  // An empty file is bad input (exit 3), not a usage error.
  if (!any) throw InputErrors({metaError(tracks_file, "", "the tracks CSV has no rows")});
  SceneWindow w;
  w.fps = o.fps > 0 ? o.fps : (meta && meta->fps > 0 ? meta->fps : inferFps(tracks));
  if (!(w.fps > 0) || !std::isfinite(w.fps))
    throw std::invalid_argument("cannot tell the frame rate of " + tracks_file +
                                " (no meta file and no track with two samples): give --fps");
  w.last_frame = o.start + o.frames - 1;
  const std::string range = " (the tracks cover frames " + std::to_string(first) + ".." +
                            std::to_string(last) + ")";
  if (o.start < first || w.last_frame > last)
    throw std::invalid_argument("window " + std::to_string(o.start) + ".." +
                                std::to_string(w.last_frame) + " is outside the data" + range);

  std::map<std::string, const AgentType*> type_by_name;
  for (const AgentType& t : base_types) type_by_name.emplace(t.name, &t);
  const int half_window = std::max(1, static_cast<int>(std::lround(o.smooth_seconds * w.fps)));
  const std::int64_t goal_target = o.start + o.goal_after;

  std::vector<Candidate> present, entering;
  std::vector<InputError> errors;
  for (const Track& t : tracks) {
    long i0 = t.indexOf(o.start);
    const bool at_start = i0 >= 0;
    if (!at_start) {
      // Entering: the first sample inside the window.
      const auto it = std::upper_bound(
          t.samples.begin(), t.samples.end(), o.start,
          [](std::int64_t f, const TrackSample& s) { return f < s.frame; });
      if (it == t.samples.end() || it->frame > w.last_frame) continue;
      i0 = static_cast<long>(it - t.samples.begin());
    }
    const auto type_it = type_by_name.find(t.type);
    if (type_it == type_by_name.end()) {
      errors.push_back(metaError(tracks_file, "", "agent " + std::to_string(t.id) +
                                                      ": unknown type '" + t.type + "'"));
      continue;
    }
    const std::size_t i = static_cast<std::size_t>(i0);
    const TrackSample& s0 = t.samples[i];
    Candidate c;
    c.type = *type_it->second;
    if (const TrackAgentInfo* info = meta ? meta->find(t.id) : nullptr;
        info && info->length > 0 && info->width > 0) {
      c.type = scaledType(c.type, info->length, info->width);
      c.has_override = true;
      c.agent.sized_from_data = true;
    }
    WindowAgent& a = c.agent;
    a.first_frame = s0.frame;
    a.def.id = t.id;
    a.def.type = t.type;
    a.def.position = s0.position;
    double heading = s0.heading, speed = s0.speed;
    if (o.velocity_from_positions) {
      std::vector<double> hs, ss;
      headingsFromVelocities(smoothedVelocities(t, w.fps, half_window), kHeadingHoldSpeed, hs, ss);
      heading = hs[i];
      speed = ss[i];
    }
    a.def.heading = wrapAngle(heading);
    a.data_speed = speed;
    a.def.speed = std::clamp(speed, 0.0, c.type.v_max);
    a.speed_clamped = a.def.speed != speed;
    if (o.history_seconds > 0.0) {
      const MotionHistory h = motionHistory(t, i, o.history_seconds, w.fps, c.type);
      a.def.preferred_speed = h.preferred_speed;
      a.def.steer = h.steer;
    }
    // The paper's goal: the position goal_after frames after the window start, or where the agent
    // disappears if that comes first. An agent entering after that frame gets goal_after frames
    // from its own first frame.
    const std::int64_t target = goal_target > s0.frame ? goal_target : s0.frame + o.goal_after;
    const std::size_t end = t.runEnd(i);
    if (t.samples[end].frame < target) {
      a.goal_frame = t.samples[end].frame;
      a.goal_at_disappearance = true;
    } else {
      a.goal_frame = target;
    }
    a.def.goal = t.samples[i + static_cast<std::size_t>(a.goal_frame - s0.frame)].position;
    if (a.goal_at_disappearance && o.goal_carries_on) {
      const TrackSample& e = t.samples[end];
      std::size_t j = end;
      while (j > static_cast<std::size_t>(i) && e.t - t.samples[j - 1].t <= kGoalCarrySeconds + 1e-9)
        --j;
      a.goal_carried_on = true;
      a.def.goal = carriedGoal(t.samples[j].position, t.samples[j].t, e.position, e.t,
                               static_cast<double>(target - e.frame) / w.fps);
    }
    a.def.goal_tolerance = o.goal_tolerance;
    a.length = c.type.length();
    a.width = c.type.width;
    (at_start ? present : entering).push_back(std::move(c));
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));

  // Start overlaps (annotation noise): larger agents first; a later agent shrinks in steps of
  // kShrinkStep down to min_scale, else it is dropped.
  std::vector<std::size_t> order(present.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    if (present[x].type.bounding_radius != present[y].type.bounding_radius)
      return present[x].type.bounding_radius > present[y].type.bounding_radius;
    return present[x].agent.def.id < present[y].agent.def.id;
  });
  std::vector<PlacedShape> placed;
  std::vector<AgentId> placed_ids;
  std::vector<bool> keep(present.size(), false);
  for (std::size_t k : order) {
    Candidate& c = present[k];
    AgentId blocker = -1;
    bool fitted = false;
    for (int step = 0;; ++step) {
      const double scale = 1.0 - kShrinkStep * step;
      if (scale < o.min_scale - 1e-12) break;
      const AgentType t = step == 0 ? c.type : scaledType(c.type, c.type.length() * scale,
                                                         c.type.width * scale);
      const PlacedShape shape = placeAt(t, c.agent.def.position, c.agent.def.heading);
      blocker = -1;
      for (std::size_t m = 0; m < placed.size() && blocker < 0; ++m)
        if (!separated(shape, placed[m])) blocker = placed_ids[m];
      if (blocker < 0) {
        if (step > 0) {
          c.type = t;
          c.has_override = true;
          c.agent.scale = scale;
          c.agent.length = t.length();
          c.agent.width = t.width;
        }
        placed.push_back(shape);
        placed_ids.push_back(c.agent.def.id);
        fitted = true;
        break;
      }
    }
    if (fitted) {
      keep[k] = true;
    } else {
      c.agent.note = "overlaps agent " + std::to_string(blocker) + " at the start even at scale " +
                     formatShort(o.min_scale);
    }
  }

  // Bounds: every window agent's samples from the start to the later of the window end and its
  // goal frame, plus the margin.
  Vec2 lo{kInf, kInf}, hi{-kInf, -kInf};
  auto extend = [&](Vec2 p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  };
  std::map<AgentId, const Track*> track_by_id;
  for (const Track& t : tracks) track_by_id.emplace(t.id, &t);
  auto extendTrack = [&](const WindowAgent& a) {
    const Track& t = *track_by_id.at(a.def.id);
    const std::int64_t until = std::max(w.last_frame, a.goal_frame);
    for (const TrackSample& s : t.samples)
      if (s.frame >= a.first_frame && s.frame <= until) extend(s.position);
    extend(a.def.goal);  // a carried-on goal lies beyond the samples
  };

  Scene scene;
  scene.name = !o.name.empty() ? o.name
               : (meta && !meta->clip.empty() ? meta->dataset + "-" + meta->clip
                                                   : std::filesystem::path(tracks_file).stem().string()) +
                     "-f" + std::to_string(o.start);
  std::replace(scene.name.begin(), scene.name.end(), '/', '-');
  scene.description = "Window of real tracks: frames " + std::to_string(o.start) + ".." +
                      std::to_string(w.last_frame) + " of " + tracks_file +
                      (meta && !meta->dataset.empty() ? " (" + meta->dataset + " " + meta->clip + ")" : "") +
                      "; goals after " + std::to_string(o.goal_after) +
                      " frames or at disappearance. See the .window.json sidecar.";
  // World needs control_interval to be a whole multiple of dt: dt = 1/fps exactly, tau = 3 dt.
  scene.dt = 1.0 / w.fps;
  scene.control_interval = 3.0 * scene.dt;
  scene.duration = static_cast<double>(o.frames - 1) * scene.dt;
  scene.method = o.method;
  scene.types = base_types;
  for (std::size_t k = 0; k < present.size(); ++k) {
    Candidate& c = present[k];
    extendTrack(c.agent);
    if (!keep[k]) {
      w.dropped.push_back(c.agent);
      continue;
    }
    if (c.has_override) {
      c.type.name = c.agent.def.type + "#" + std::to_string(c.agent.def.id);
      scene.types.push_back(c.type);
      c.agent.def.type = c.type.name;
    }
    scene.agents.push_back(c.agent.def);
    c.agent.def.type = c.agent.def.type.substr(0, c.agent.def.type.find('#'));
    if (c.agent.scale < 1) ++w.shrunk;
    if (c.agent.speed_clamped) ++w.clamped;
    w.agents.push_back(c.agent);
  }
  for (Candidate& c : entering) {
    extendTrack(c.agent);
    w.entering.push_back(c.agent);
  }
  if (scene.agents.empty())
    throw std::invalid_argument("no agent of " + tracks_file + " can be placed at frame " +
                                std::to_string(o.start));
  scene.bounds_min = lo - Vec2{o.margin, o.margin};
  scene.bounds_max = hi + Vec2{o.margin, o.margin};
  if (!(scene.bounds_max.x > scene.bounds_min.x)) {
    scene.bounds_min.x -= 1.0;
    scene.bounds_max.x += 1.0;
  }
  if (!(scene.bounds_max.y > scene.bounds_min.y)) {
    scene.bounds_min.y -= 1.0;
    scene.bounds_max.y += 1.0;
  }

  // The loader is the judge: a scene this function builds must load.
  const std::string text = sceneToJson(scene);
  try {
    w.scene = parseScene(text, scene.name + ".json", builtinTypes());
  } catch (const InputErrors& e) {
    std::string msg = "internal error: the window scene does not load:";
    for (const InputError& err : e.errors()) msg += "\n  " + err.format();
    throw std::runtime_error(msg);
  }
  return w;
}

std::string windowSidecarJson(const SceneWindow& w, const TracksMeta* meta,
                              const WindowOptions& o, const WindowSource& src) {
  Json j;
  j["format"] = "autorvo-window";
  j["version"] = 1;
  j["scene"] = src.scene_path;
  j["tracks"] = src.tracks_path;
  j["tracks_sha256"] = src.tracks_sha256;
  j["tracks_meta"] = src.meta_path;
  if (meta) {
    j["dataset"] = meta->dataset;
    j["clip"] = meta->clip;
    j["citation"] = meta->citation;
    j["license"] = meta->license;
  }
  j["fps"] = w.fps;
  j["dt"] = w.scene.dt;
  j["control_interval"] = w.scene.control_interval;
  j["start_frame"] = o.start;
  j["frames"] = o.frames;
  j["last_frame"] = w.last_frame;
  j["goal_after"] = o.goal_after;
  j["goal_carries_on"] = o.goal_carries_on;
  j["step_to_frame"] = "simulation step k (t = k * dt) is tracks frame start_frame + k";
  j["velocity"] = o.velocity_from_positions ? "smoothed finite differences of the positions"
                                            : "heading and speed columns of the tracks CSV";
  j["counts"] = {{"agents", w.agents.size()},     {"entering", w.entering.size()},
                 {"dropped", w.dropped.size()},   {"shrunk", w.shrunk},
                 {"speed_clamped", w.clamped}};
  auto agentJson = [](const WindowAgent& a, bool with_pose) {
    Json x;
    x["id"] = a.def.id;
    x["type"] = a.def.type;
    if (with_pose) {
      x["first_frame"] = a.first_frame;
      x["position"] = pointJson(a.def.position);
      x["heading_deg"] = radToDeg(a.def.heading);
      x["speed"] = a.def.speed;
      x["goal"] = pointJson(a.def.goal);
    }
    x["goal_frame"] = a.goal_frame;
    x["goal_rule"] = !a.goal_at_disappearance ? "after goal_after frames"
                     : a.goal_carried_on       ? "disappears, carried on"
                                               : "disappears";
    x["length"] = a.length;
    x["width"] = a.width;
    x["size"] = a.sized_from_data ? "data" : "type default";
    if (a.scale < 1) x["scale"] = a.scale;
    x["data_speed"] = a.data_speed;
    if (a.speed_clamped) x["speed_clamped"] = true;
    if (!a.note.empty()) x["reason"] = a.note;
    return x;
  };
  Json agents = Json::array(), entering = Json::array(), dropped = Json::array();
  for (const WindowAgent& a : w.agents) agents.push_back(agentJson(a, false));
  for (const WindowAgent& a : w.entering) entering.push_back(agentJson(a, true));
  for (const WindowAgent& a : w.dropped) dropped.push_back(agentJson(a, true));
  j["agents"] = agents;
  j["entering_note"] =
      "agents that appear after start_frame are not in the scene (the world has no spawn times); "
      "their first pose and goal are listed here";
  j["entering"] = entering;
  j["dropped"] = dropped;
  return j.dump(1) + "\n";
}

}  // namespace arvo
