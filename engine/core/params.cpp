#include "engine/core/params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <system_error>

namespace arvo {

namespace {

std::size_t editDistance(const std::string& a, const std::string& b) {
  // Two-row Levenshtein: names are short, so O(|a| |b|) is negligible.
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, substitution});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

/// Shortest decimal text that parses back to exactly `v`.
std::string formatReal(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

const char* kindName(ParamKind k) {
  switch (k) {
    case ParamKind::Real: return "real number";
    case ParamKind::Int: return "integer";
    case ParamKind::Bool: return "boolean";
    case ParamKind::Choice: return "choice";
  }
  return "?";
}

/// "a real number in [0, 1] m", "one of {a, b}", "true or false".
std::string expectation(const ParamSpec& s) {
  switch (s.kind) {
    case ParamKind::Bool: return "true or false";
    case ParamKind::Choice: {
      std::string out = "one of {";
      for (std::size_t i = 0; i < s.choices.size(); ++i) {
        if (i) out += ", ";
        out += s.choices[i];
      }
      return out + "}";
    }
    case ParamKind::Real:
    case ParamKind::Int: {
      std::string out = std::string("a ") + kindName(s.kind) + " in [" + formatReal(s.min) + ", " +
                        formatReal(s.max) + "]";
      if (!s.units.empty() && s.units != "1") out += " " + s.units;
      return out;
    }
  }
  return "?";
}

std::string unknownMessage(const std::string& name) {
  std::string msg = "unknown parameter '" + name + "'";
  const std::string near = ParamTable::instance().nearest(name);
  // Suggest only plausible typos; an unrelated name would mislead.
  const std::size_t longer = std::max(name.size(), near.size());
  if (!near.empty() && editDistance(name, near) <= std::max<std::size_t>(2, longer / 3))
    msg += " (did you mean '" + near + "'?)";
  else
    msg += " (list them with: autorvo list-params)";
  return msg;
}

bool parseDouble(const std::string& text, double& out) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  const auto res = std::from_chars(first, last, out);
  return res.ec == std::errc() && res.ptr == last && first != last;
}

}  // namespace

ParamTable& ParamTable::instance() {
  static ParamTable table;
  return table;
}

void ParamTable::add(std::vector<ParamSpec> specs) {
  for (ParamSpec& s : specs) {
    if (s.name.empty()) throw std::logic_error("ParamTable::add: empty parameter name");
    if (find(s.name)) throw std::logic_error("ParamTable::add: duplicate parameter '" + s.name + "'");
    if (s.kind == ParamKind::Choice) {
      const double n = static_cast<double>(s.choices.size());
      if (s.choices.empty() || s.default_value < 0 || s.default_value >= n ||
          s.default_value != std::floor(s.default_value))
        throw std::logic_error("ParamTable::add: bad choice default for '" + s.name + "'");
      s.min = 0;
      s.max = n - 1;
    } else if (s.kind == ParamKind::Bool) {
      if (s.default_value != 0.0 && s.default_value != 1.0)
        throw std::logic_error("ParamTable::add: bool default must be 0 or 1 for '" + s.name + "'");
      s.min = 0;
      s.max = 1;
    } else if (!(s.min <= s.default_value && s.default_value <= s.max) ||
               !std::isfinite(s.min) || !std::isfinite(s.max)) {
      throw std::logic_error("ParamTable::add: default outside [min, max] for '" + s.name + "'");
    }
    specs_.push_back(std::move(s));
  }
}

const ParamSpec* ParamTable::find(const std::string& name) const {
  for (const ParamSpec& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

std::string ParamTable::nearest(const std::string& name) const {
  const ParamSpec* best = nullptr;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const ParamSpec& s : specs_) {
    const std::size_t d = editDistance(name, s.name);
    // Ties go to the alphabetically first name so the suggestion does not depend on
    // registration order.
    if (d < best_d || (d == best_d && s.name < best->name)) {
      best = &s;
      best_d = d;
    }
  }
  return best ? best->name : std::string();
}

ParamSet ParamSet::defaults() {
  registerEngineParams();
  ParamSet p;
  for (const ParamSpec& s : ParamTable::instance().all()) p.values_[s.name] = s.default_value;
  return p;
}

double ParamSet::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  // Registered after this set was made: its default is the value.
  if (const ParamSpec* s = ParamTable::instance().find(name)) return s->default_value;
  throw std::out_of_range("unknown parameter '" + name + "'");
}

std::string ParamSet::getChoice(const std::string& name) const {
  const ParamSpec* s = ParamTable::instance().find(name);
  if (!s) throw std::out_of_range("unknown parameter '" + name + "'");
  if (s->kind != ParamKind::Choice)
    throw std::out_of_range("parameter '" + name + "' is not a choice");
  const auto i = static_cast<std::size_t>(get(name));
  return i < s->choices.size() ? s->choices[i] : std::string();
}

std::optional<std::string> ParamSet::set(const std::string& name, double value) {
  const ParamSpec* s = ParamTable::instance().find(name);
  if (!s) return unknownMessage(name);
  const std::string head = "parameter '" + name + "': value ";
  if (!std::isfinite(value))
    return head + formatReal(value) + " is not finite (expected " + expectation(*s) + ")";
  switch (s->kind) {
    case ParamKind::Bool:
      if (value != 0.0 && value != 1.0)
        return head + formatReal(value) + " is not a boolean (expected true or false, or 1 or 0)";
      break;
    case ParamKind::Choice:
      if (value != std::floor(value) || value < s->min || value > s->max)
        return head + formatReal(value) + " is not a choice index (expected " + expectation(*s) +
               " or an index in [0, " + formatReal(s->max) + "])";
      break;
    case ParamKind::Int:
      if (value != std::floor(value))
        return head + formatReal(value) + " is not an integer (expected " + expectation(*s) + ")";
      [[fallthrough]];
    case ParamKind::Real:
      if (value < s->min || value > s->max)
        return head + formatReal(value) + " is out of range (expected " + expectation(*s) + ")";
      break;
  }
  values_[name] = value;
  return std::nullopt;
}

std::optional<std::string> ParamSet::setFromString(const std::string& name,
                                                   const std::string& text) {
  const ParamSpec* s = ParamTable::instance().find(name);
  if (!s) return unknownMessage(name);
  const std::string head = "parameter '" + name + "': value '" + text + "' ";
  switch (s->kind) {
    case ParamKind::Bool:
      if (text == "true" || text == "1") return set(name, 1.0);
      if (text == "false" || text == "0") return set(name, 0.0);
      return head + "is not a boolean (expected true, false, 1 or 0)";
    case ParamKind::Choice:
      for (std::size_t i = 0; i < s->choices.size(); ++i)
        if (s->choices[i] == text) return set(name, static_cast<double>(i));
      return head + "is not a valid choice (expected " + expectation(*s) + ")";
    case ParamKind::Int:
    case ParamKind::Real: {
      double v = 0;
      if (!parseDouble(text, v))
        return head + "is not a number (expected " + expectation(*s) + ")";
      return set(name, v);
    }
  }
  return head + "has an unknown kind";
}

std::string ParamSet::toString(const std::string& name) const {
  const ParamSpec* s = ParamTable::instance().find(name);
  const double v = get(name);  // throws for unknown names
  if (!s) return formatReal(v);
  switch (s->kind) {
    case ParamKind::Bool: return v != 0.0 ? "true" : "false";
    case ParamKind::Choice: return getChoice(name);
    case ParamKind::Int: return formatReal(std::floor(v));
    case ParamKind::Real: return formatReal(v);
  }
  return formatReal(v);
}

namespace {

const ParamFields<WorldParams>& worldFields() {
  using P = WorldParams;
  static const ParamFields<WorldParams> fields = ParamFields<WorldParams>()
      .real("world.neighbour_cell", &P::neighbour_cell, 0.5, 100.0, "m",
            "cell size of the spatial index over agents' bounding circles")
      .flag("world.remove_at_goal", &P::remove_at_goal,
            "an agent leaves the world the step after it reaches its goal (a sink, like an exit "
            "of a drone clip); off: it stops and holds its goal (the paper)");
  return fields;
}

const ParamFields<MetricsParams>& metricsFields() {
  using P = MetricsParams;
  static const ParamFields<MetricsParams> fields = ParamFields<MetricsParams>()
      .real("metrics.collision_depth", &P::collision_depth, 0.0, 1.0, "m",
            "penetration depth above which an overlapping pair counts as a collision")
      .real("metrics.kinematic_tolerance", &P::kinematic_tolerance, 0.0, 0.1, "1",
            "relative slack allowed when checking speed, acceleration and steering limits")
      .real("metrics.gridlock_time", &P::gridlock_time, 0.1, 3600.0, "s",
            "standstill time after which an agent that has not reached its goal counts as "
            "gridlocked")
      .real("metrics.stall_time", &P::stall_time, 0.1, 3600.0, "s",
            "an agent not at its goal that gets no metrics.stall_progress closer to it for this "
            "long counts as stalled (moving or not)")
      .real("metrics.stall_progress", &P::stall_progress, 0.0, 100.0, "m",
            "progress towards the goal that resets the stall clock");
  return fields;
}

}  // namespace

WorldParams WorldParams::from(const ParamSet& params) { return worldFields().read(&params); }
MetricsParams MetricsParams::from(const ParamSet& params) { return metricsFields().read(&params); }

void registerEngineParams() {
  static std::once_flag once;
  std::call_once(once, [] {
    ParamTable::instance().add(metricsFields().specs());
    ParamTable::instance().add(worldFields().specs());
  });
}

}  // namespace arvo
