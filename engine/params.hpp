// The one parameter table: name, default, range, units, doc. It feeds the scene loader,
// `--set key=value`, run.json, the JSON schema and the GUI sliders.
#pragma once
#include <map>
#include <optional>
#include <string>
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

/// Registers the engine's own parameters (world.*) once; safe to call repeatedly.
/// Navigation methods register theirs in autorvo/registry.cpp (registerAllParams()).
void registerEngineParams();

}  // namespace arvo
