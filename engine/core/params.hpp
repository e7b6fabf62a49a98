// The one parameter table: name, default, range, units, doc. It feeds the scene loader,
// `--set key=value`, run.json, the JSON schema and the GUI sliders.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace arvo {

enum class ParamKind { Real, Int, Bool, Choice };

struct ParamSpec {
  std::string name;          ///< dotted, e.g. "autorvo.a" or "orca.time_horizon"
  ParamKind kind = ParamKind::Real;
  double default_value = 0;  ///< for Choice: index into choices; for Bool: 0 or 1
  double min = 0;            ///< inclusive range (Real, Int)
  double max = 0;
  std::string units;         ///< "m", "s", "rad", "1", ...
  std::string doc;           ///< one line shown in --help, tooltips and the schema
  std::vector<std::string> choices;  ///< for Choice
};

/// Global registry of parameter specs. Modules register their entries at start-up through
/// registerParams(); lookups are by exact name.
class ParamTable {
 public:
  static ParamTable& instance();
  /// Adds specs; a duplicate name throws std::logic_error (a programming error).
  void add(std::vector<ParamSpec> specs);
  const ParamSpec* find(const std::string& name) const;
  const std::vector<ParamSpec>& all() const { return specs_; }
  /// Closest registered name by edit distance, for "did you mean" messages.
  std::string nearest(const std::string& name) const;

 private:
  std::vector<ParamSpec> specs_;
};

/// Resolved parameter values (every table entry has a value). Values are stored as double.
class ParamSet {
 public:
  /// All defaults from the table.
  static ParamSet defaults();
  double get(const std::string& name) const;  ///< throws std::out_of_range if unknown
  int getInt(const std::string& name) const { return static_cast<int>(get(name)); }
  bool getBool(const std::string& name) const { return get(name) != 0.0; }
  /// Choice as its string.
  std::string getChoice(const std::string& name) const;
  /// Checks name, kind and range; returns an error message or nullopt on success.
  std::optional<std::string> set(const std::string& name, double value);
  /// Parses text ("0.5", "true", "literal") for the entry's kind; error message or nullopt.
  std::optional<std::string> setFromString(const std::string& name, const std::string& text);
  /// Value rendered as text the way setFromString reads it back.
  std::string toString(const std::string& name) const;
  const std::map<std::string, double>& values() const { return values_; }
  bool operator==(const ParamSet& o) const { return values_ == o.values_; }

 private:
  std::map<std::string, double> values_;
};

/// One declaration per parameter of a settings struct S: the table entry (name, kind, range,
/// units, doc; the default is S's own initialiser) together with the field it fills. specs()
/// feeds the table (and through it --set, the GUI sliders, the schema); read() fills an S from a
/// ParamSet, so no second list of names exists anywhere.
template <class S>
class ParamFields {
 public:
  ParamFields& real(const char* name, double S::*field, double lo, double hi, const char* units,
                    const char* doc) {
    return add({name, ParamKind::Real, defaults_.*field, lo, hi, units, doc, {}},
               [field, lo, hi](S& s, double v) { s.*field = std::clamp(v, lo, hi); },
               [field](const S& s) { return s.*field; });
  }
  ParamFields& integer(const char* name, int S::*field, int lo, int hi, const char* doc) {
    return add({name, ParamKind::Int, static_cast<double>(defaults_.*field),
                static_cast<double>(lo), static_cast<double>(hi), "1", doc, {}},
               [field, lo, hi](S& s, double v) {
                 s.*field = std::clamp(static_cast<int>(std::lround(v)), lo, hi);
               },
               [field](const S& s) { return static_cast<double>(s.*field); });
  }
  ParamFields& flag(const char* name, bool S::*field, const char* doc) {
    return add({name, ParamKind::Bool, defaults_.*field ? 1.0 : 0.0, 0.0, 1.0, "1", doc, {}},
               [field](S& s, double v) { s.*field = v != 0.0; },
               [field](const S& s) { return s.*field ? 1.0 : 0.0; });
  }
  /// A choice stored as its index: an int or an enum whose values are 0..choices-1 in order.
  template <class E>
  ParamFields& choice(const char* name, E S::*field, std::vector<std::string> choices,
                      const char* doc) {
    static_assert(std::is_enum_v<E> || std::is_integral_v<E>);
    const int last = static_cast<int>(choices.size()) - 1;
    return add({name, ParamKind::Choice, static_cast<double>(defaults_.*field), 0.0,
                static_cast<double>(last), "", doc, std::move(choices)},
               [field, last](S& s, double v) {
                 s.*field = static_cast<E>(std::clamp(static_cast<int>(std::lround(v)), 0, last));
               },
               [field](const S& s) { return static_cast<double>(s.*field); });
  }
  /// A two-way choice stored as a bool: true exactly when the choice is `true_choice`.
  ParamFields& choice(const char* name, bool S::*field, std::vector<std::string> choices,
                      std::size_t true_choice, const char* doc) {
    const double true_index = static_cast<double>(true_choice);
    const double default_index = defaults_.*field ? true_index : 1.0 - true_index;
    return add({name, ParamKind::Choice, default_index, 0.0,
                static_cast<double>(choices.size()) - 1.0, "", doc, std::move(choices)},
               [field, true_index](S& s, double v) { s.*field = std::lround(v) == true_index; },
               [field, true_index](const S& s) {
                 return s.*field ? true_index : 1.0 - true_index;
               });
  }

  std::vector<ParamSpec> specs() const {
    std::vector<ParamSpec> out;
    for (const Field& f : fields_) out.push_back(f.spec);
    return out;
  }
  /// The table value of every field of `s`, in the order of specs().
  std::vector<double> values(const S& s) const {
    std::vector<double> out;
    for (const Field& f : fields_) out.push_back(f.value(s));
    return out;
  }
  /// S from `params` (nullptr: S's defaults); an entry missing from the set keeps its default.
  S read(const ParamSet* params) const {
    S s = defaults_;
    if (params == nullptr) return s;
    const std::map<std::string, double>& values = params->values();
    for (const Field& f : fields_) {
      const auto it = values.find(f.spec.name);
      if (it != values.end()) f.assign(s, it->second);
    }
    return s;
  }

 private:
  struct Field {
    ParamSpec spec;
    std::function<void(S&, double)> assign;  ///< value within the spec's range (ParamSet::set)
    std::function<double(const S&)> value;   ///< the field as a table value
  };
  ParamFields& add(ParamSpec spec, std::function<void(S&, double)> assign,
                   std::function<double(const S&)> value) {
    fields_.push_back({std::move(spec), std::move(assign), std::move(value)});
    return *this;
  }
  S defaults_{};
  std::vector<Field> fields_;
};

/// "world.*": the simulation loop's own settings.
struct WorldParams {
  double neighbour_cell = 5.0;  ///< m, [0.5, 100]: cell of the spatial index over bounding circles
  bool remove_at_goal = false;  ///< an agent leaves the step after it reaches its goal (a sink)
  /// From a set (entries it lacks keep their defaults).
  static WorldParams from(const ParamSet& params);
};

/// "metrics.*": what the run metrics count as a collision, a violation, a gridlock, a stall.
struct MetricsParams {
  double collision_depth = 0.01;      ///< m, [0, 1]: penetration that counts as a collision
  double kinematic_tolerance = 1e-6;  ///< relative slack of the speed / steering limit checks
  double gridlock_time = 10.0;        ///< s: standstill away from the goal that is a gridlock
  double stall_time = 20.0;           ///< s: no stall_progress for this long is a stall
  double stall_progress = 1.0;        ///< m: progress towards the goal that resets the stall clock
  static MetricsParams from(const ParamSet& params);
};

/// Registers the engine's own parameters (world.*) once; safe to call repeatedly.
/// Navigation methods register theirs in autorvo/registry.cpp (registerAllParams()).
void registerEngineParams();

}  // namespace arvo
