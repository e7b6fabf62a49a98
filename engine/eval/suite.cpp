#include "engine/eval/suite.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "engine/core/roadmap.hpp"

namespace arvo::suite {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::uint64_t parseSeed(const std::string& s, const std::string& token) {
  if (s.empty() || s.size() > 19 || s.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument("'" + token + "' is not a seed or a range A-B of seeds");
  const std::uint64_t v = std::stoull(s);
  if (v == 0) throw std::invalid_argument("'" + token + "': seeds start at 1");
  return v;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

std::vector<std::uint64_t> parseSeedRanges(const std::string& text) {
  if (trim(text).empty()) throw std::invalid_argument("empty seed list (expected e.g. 1-10 or 1000-1099)");
  std::vector<std::uint64_t> seeds;
  std::set<std::uint64_t> seen;
  for (const std::string& raw : split(text, ',')) {
    const std::string token = trim(raw);
    if (token.empty()) throw std::invalid_argument("empty entry in seed list '" + text + "'");
    const auto dash = token.find('-');
    std::uint64_t a, b;
    if (dash == std::string::npos) {
      a = b = parseSeed(token, token);
    } else {
      a = parseSeed(trim(token.substr(0, dash)), token);
      b = parseSeed(trim(token.substr(dash + 1)), token);
      if (a > b) throw std::invalid_argument("'" + token + "': the range runs backwards");
    }
    if (b - a >= kMaxSeeds || seeds.size() + (b - a + 1) > kMaxSeeds)
      throw std::invalid_argument("'" + text + "' has more than " + std::to_string(kMaxSeeds) + " seeds");
    for (std::uint64_t s = a; s <= b; ++s) {
      if (!seen.insert(s).second)
        throw std::invalid_argument("seed " + std::to_string(s) + " appears twice in '" + text + "'");
      seeds.push_back(s);
    }
  }
  return seeds;
}

std::string formatSeedRanges(std::vector<std::uint64_t> seeds) {
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  std::string out;
  for (std::size_t i = 0; i < seeds.size();) {
    std::size_t j = i;
    while (j + 1 < seeds.size() && seeds[j + 1] == seeds[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(seeds[i]);
    if (j > i) out += "-" + std::to_string(seeds[j]);
    i = j + 1;
  }
  return out;
}

SeedPolicy seedPolicy(const std::vector<std::uint64_t>& seeds) {
  bool dev = false, rep = false;
  for (std::uint64_t s : seeds) (s >= kFirstReportingSeed ? rep : dev) = true;
  if (dev && rep) return SeedPolicy::Mixed;
  if (rep) return SeedPolicy::Reporting;
  if (dev) return SeedPolicy::Development;
  return SeedPolicy::None;
}

const char* seedPolicyName(SeedPolicy p) {
  switch (p) {
    case SeedPolicy::Development: return "development";
    case SeedPolicy::Reporting: return "reporting";
    case SeedPolicy::Mixed: return "mixed";
    case SeedPolicy::None: break;
  }
  return "none";
}

bool validLabel(const std::string& label) {
  if (label.empty()) return false;
  for (char c : label)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return false;
  return true;
}

Variant parseVariant(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("'" + text + "': expected LABEL=METHOD[,key=value...]");
  Variant v;
  v.label = text.substr(0, eq);
  if (!validLabel(v.label))
    throw std::invalid_argument("'" + text + "': the label '" + v.label +
                                "' must be letters, digits, '.', '_' or '-'");
  const std::vector<std::string> parts = split(text.substr(eq + 1), ',');
  v.method = parts[0];
  if (v.method.empty()) throw std::invalid_argument("'" + text + "': no method after '" + v.label + "='");
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const auto e = parts[i].find('=');
    if (e == std::string::npos || e == 0)
      throw std::invalid_argument("'" + text + "': '" + parts[i] + "' is not key=value");
    v.sets.push_back(parts[i]);
  }
  return v;
}

std::vector<PlanRow> buildPlan(const PlanRequest& req) {
  if (req.variants.empty()) throw std::invalid_argument("no method or variant to run");
  if (req.families.empty() && req.scene_files.empty())
    throw std::invalid_argument("no family and no scene file to run");
  if (!req.families.empty() && req.seeds.empty())
    throw std::invalid_argument("generated families need seeds");
  std::set<std::string> labels;
  for (const Variant& v : req.variants)
    if (!labels.insert(v.label).second) throw std::invalid_argument("label '" + v.label + "' appears twice");
  std::set<std::string> families;
  for (const std::string& f : req.families)
    if (!families.insert(f).second) throw std::invalid_argument("family '" + f + "' appears twice");
  std::vector<PlanRow> rows;
  auto add = [&](const std::string& family, const std::string& scene, std::uint64_t seed) {
    for (const Variant& v : req.variants) {
      PlanRow r;
      r.row = static_cast<long>(rows.size());
      r.family = family;
      r.scene = scene;
      r.seed = seed;
      r.label = v.label;
      r.method = v.method;
      r.sets = v.sets;
      rows.push_back(std::move(r));
    }
  };
  for (const std::string& f : req.families)
    for (std::uint64_t s : req.seeds) add(f, "", s);
  const std::vector<std::uint64_t> own{0};
  for (const std::string& file : req.scene_files)
    for (std::uint64_t s : req.seeds.empty() ? own : req.seeds) add(kFilesFamily, file, s);
  return rows;
}

double freeFlowTime(double distance, double v0, double speed, double accel) {
  if (!(distance > 0.0) || !(speed > 0.0)) return 0.0;
  v0 = std::max(0.0, v0);
  if (v0 >= speed || !(accel > 0.0)) return distance / std::max(speed, v0);
  const double d_acc = (speed * speed - v0 * v0) / (2.0 * accel);
  if (d_acc >= distance) return (std::sqrt(v0 * v0 + 2.0 * accel * distance) - v0) / accel;
  return (speed - v0) / accel + (distance - d_acc) / speed;
}

std::vector<FreeFlow> freeFlowTimes(const Scene& scene) {
  std::map<double, Roadmap> roadmaps;  // by clearance: one per body width
  std::vector<FreeFlow> out;
  out.reserve(scene.agents.size());
  AgentId next_id = 0;  // World::addAgent's rule, so ids match metrics.json's arrivals
  for (const AgentDef& a : scene.agents) {
    const AgentId id = a.id >= 0 ? a.id : next_id;
    next_id = std::max(next_id, id + 1);
    const auto t = std::find_if(scene.types.begin(), scene.types.end(),
                                [&](const AgentType& ty) { return ty.name == a.type; });
    if (t == scene.types.end())
      throw std::invalid_argument("agent " + std::to_string(a.id) + ": unknown type '" + a.type + "'");
    const double clearance = 0.5 * t->width;
    auto it = roadmaps.find(clearance);
    if (it == roadmaps.end()) it = roadmaps.emplace(clearance, Roadmap(scene.obstacles, clearance)).first;
    const Waypoint w = it->second.next(a.position, a.goal);
    FreeFlow f;
    f.id = id;
    f.path_m = norm(w.point - a.position) + w.remaining;
    f.speed_mps = a.preferred_speed > 0.0 ? std::min(a.preferred_speed, t->v_max) : 0.5 * t->v_max;
    f.time_s = freeFlowTime(f.path_m - a.goal_tolerance, a.speed, f.speed_mps, t->a_max);
    out.push_back(f);
  }
  return out;
}

double RowOutcome::arrivalShare() const {
  return agents > 0 ? static_cast<double>(at_goal) / static_cast<double>(agents) : 1.0;
}

double RowOutcome::timeEfficiency() const {
  double travel = 0.0, free = 0.0;
  for (const AgentOutcome& a : agent_outcomes) {
    if (a.arrival_s < 0.0 || !(a.free_flow_s > 0.0)) continue;
    travel += a.arrival_s;
    free += a.free_flow_s;
  }
  return free > 0.0 ? travel / free : kNaN;
}

Spread spread(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
               values.end());
  Spread s;
  s.n = values.size();
  if (values.empty()) {
    s.min = s.p25 = s.median = s.p75 = s.p90 = s.max = s.mean = kNaN;
    return s;
  }
  std::sort(values.begin(), values.end());
  auto q = [&](double p) {
    const double h = p * static_cast<double>(values.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  s.min = values.front();
  s.max = values.back();
  s.p25 = q(0.25);
  s.median = q(0.5);
  s.p75 = q(0.75);
  s.p90 = q(0.9);
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  return s;
}

GroupStats groupStats(const std::string& group, const std::string& label,
                      const std::vector<const RowOutcome*>& rows) {
  GroupStats g;
  g.group = group;
  g.label = label;
  std::vector<double> shares, scene_eff, agent_eff;
  for (const RowOutcome* r : rows) {
    if (!r->ok) {
      ++g.failed;
      continue;
    }
    ++g.scenes;
    g.agents += r->agents;
    g.at_goal += r->at_goal;
    const double share = r->arrivalShare();
    shares.push_back(100.0 * share);
    if (share >= 0.95) ++g.scenes_95;
    g.collision_pairs += r->collision_pairs;
    g.obstacle_collisions += r->obstacle_collisions;
    g.kinematic_violations += r->kinematic_violations;
    g.stalled += r->stalled;
    g.gridlocked += r->gridlocked;
    if (r->collision_pairs > 0 || r->obstacle_collisions > 0) ++g.scenes_with_contact;
    g.not_arrived += r->agents - r->at_goal;
    scene_eff.push_back(r->timeEfficiency());
    for (const AgentOutcome& a : r->agent_outcomes)
      if (a.arrival_s >= 0.0 && a.free_flow_s > 0.0) agent_eff.push_back(a.arrival_s / a.free_flow_s);
    g.decisions += r->decisions;
    g.cpu_s += r->cpu_s;
    g.wall_s += r->wall_s;
  }
  g.at_goal_pct = g.agents > 0 ? 100.0 * static_cast<double>(g.at_goal) / static_cast<double>(g.agents) : kNaN;
  g.scenes_95_pct = g.scenes > 0 ? 100.0 * g.scenes_95 / g.scenes : kNaN;
  g.scene_at_goal_pct = spread(shares);
  g.scene_efficiency = spread(scene_eff);
  g.agent_efficiency = spread(agent_eff);
  g.decisions_per_cpu_s = g.cpu_s > 0.0 ? static_cast<double>(g.decisions) / g.cpu_s : 0.0;
  return g;
}

std::vector<GroupStats> aggregate(const std::vector<RowOutcome>& rows,
                                  const std::vector<std::string>& families,
                                  const std::vector<std::string>& labels) {
  std::vector<GroupStats> out;
  auto select = [&](auto keep, const std::string& label) {
    std::vector<const RowOutcome*> sel;
    for (const RowOutcome& r : rows)
      if (r.label == label && keep(r)) sel.push_back(&r);
    return sel;
  };
  for (const std::string& f : families)
    for (const std::string& l : labels)
      out.push_back(groupStats(f, l, select([&](const RowOutcome& r) { return r.family == f; }, l)));
  for (const std::string& l : labels)
    out.push_back(groupStats("all", l, select([](const RowOutcome&) { return true; }, l)));
  bool with = false, without = false;
  for (const RowOutcome& r : rows) (r.has_obstacles ? with : without) = true;
  if (with && without)
    for (const char* cls : {"obstacle-free", "with obstacles"}) {
      const bool want = std::string(cls) == "with obstacles";
      for (const std::string& l : labels)
        out.push_back(groupStats(cls, l, select([&](const RowOutcome& r) { return r.has_obstacles == want; }, l)));
    }
  return out;
}

std::vector<const RowOutcome*> worstRows(const std::vector<const RowOutcome*>& rows, std::size_t limit) {
  std::vector<const RowOutcome*> bad;
  for (const RowOutcome* r : rows)
    if (!r->ok || r->collision_pairs > 0 || r->obstacle_collisions > 0 || r->arrivalShare() < 0.95)
      bad.push_back(r);
  std::sort(bad.begin(), bad.end(), [](const RowOutcome* a, const RowOutcome* b) {
    if (a->ok != b->ok) return !a->ok;
    if (a->arrivalShare() != b->arrivalShare()) return a->arrivalShare() < b->arrivalShare();
    const auto ca = a->collision_pairs + a->obstacle_collisions, cb = b->collision_pairs + b->obstacle_collisions;
    if (ca != cb) return ca > cb;
    return a->row < b->row;
  });
  if (bad.size() > limit) bad.resize(limit);
  return bad;
}

}  // namespace arvo::suite
