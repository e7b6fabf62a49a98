#include "headless/suite_folder.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "engine/core/io.hpp"

namespace fs = std::filesystem;

namespace arvo::cli {

namespace {

std::string shellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                        "._-/=,:+@%") == std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string joinList(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ",") + s;
  return out;
}

/// suite.json's /parameters has every key the commands read, of the right kind.
void checkParameters(const nlohmann::ordered_json& meta, const std::string& file) {
  using J = nlohmann::ordered_json;
  std::vector<InputError> errors;
  if (!meta.contains("parameters") || !meta["parameters"].is_object())
    throw InputErrors({inputError(file, "/parameters", "expected an object")});
  const J& p = meta["parameters"];
  auto need = [&](const char* key, const char* what, auto ok) {
    if (!p.contains(key) || !ok(p[key])) errors.push_back(inputError(file, std::string("/parameters/") + key, what));
  };
  auto strings = [](const J& v) {
    if (!v.is_array()) return false;
    for (const J& x : v)
      if (!x.is_string()) return false;
    return true;
  };
  need("families", "expected an array of family names", strings);
  need("scenes", "expected an array of scene paths", strings);
  need("seeds", "expected a string of seed ranges", [](const J& v) { return v.is_string(); });
  need("variants", "expected a non-empty array of {label, method, sets}", [&](const J& v) {
    if (!v.is_array() || v.empty()) return false;
    for (const J& x : v)
      if (!x.is_object() || !x.contains("label") || !x["label"].is_string() || !x.contains("method") ||
          !x["method"].is_string() || !x.contains("sets") || !strings(x["sets"]))
        return false;
    return true;
  });
  need("sets", "expected an array of key=value", strings);
  need("agents", "expected null or an integer", [](const J& v) { return v.is_null() || v.is_number_integer(); });
  need("density", "expected null or a number", [](const J& v) { return v.is_null() || v.is_number(); });
  need("mix", "expected a string", [](const J& v) { return v.is_string(); });
  need("knobs", "expected an object of numbers", [](const J& v) {
    if (!v.is_object()) return false;
    for (const auto& [k, x] : v.items())
      if (!x.is_number()) return false;
    return true;
  });
  need("duration", "expected null or a number", [](const J& v) { return v.is_null() || v.is_number(); });
  need("keep_trajectories", "expected true or false", [](const J& v) { return v.is_boolean(); });
  if (!errors.empty()) throw InputErrors(std::move(errors));
}

}  // namespace

const std::vector<std::string>& suitePlanColumns() {
  static const std::vector<std::string> cols{"row",  "family", "scene",   "scene_sha256", "seed",
                                             "label", "method", "sets",   "agents",       "density",
                                             "mix",  "knobs",  "duration", "command"};
  return cols;
}

std::vector<std::string> SuitePlanRow::fields() const {
  return {std::to_string(plan.row),
          plan.family,
          plan.scene,
          scene_sha256,
          plan.seed > 0 ? std::to_string(plan.seed) : "",
          plan.label,
          plan.method,
          joinList(sets),
          agents > 0 ? std::to_string(agents) : "",
          density > 0 ? shortNumText(density) : "",
          mix,
          knobs,
          duration ? shortNumText(*duration) : "",
          command};
}

std::vector<std::pair<std::string, double>> parseNumberAssignments(const std::string& text) {
  std::vector<std::pair<std::string, double>> out;
  for (const std::string& item : splitList(text)) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw std::invalid_argument("'" + item + "' is not name=number");
    const std::string value = item.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0' || !std::isfinite(v))
      throw std::invalid_argument("'" + value + "' in '" + item + "' is not a finite number");
    out.emplace_back(item.substr(0, eq), v);
  }
  return out;
}

GeneratorRequest suiteGeneratorRequest(const SuitePlanRow& r) {
  GeneratorRequest req;
  req.family = r.plan.family;
  req.seed = r.plan.seed;
  req.agents = r.agents;
  req.density = r.density;
  req.mix = parseNumberAssignments(r.mix);
  req.knobs = parseNumberAssignments(r.knobs);
  req.method = r.plan.method;
  return req;
}

std::string suiteReproduceCommand(const SuitePlanRow& r) {
  const std::string stem = "suite-row-" + std::to_string(r.plan.row);
  std::string cmd;
  std::string scene = r.plan.scene;
  if (r.plan.family != suite::kFilesFamily) {
    scene = stem + ".json";
    cmd = generatorCommand(suiteGeneratorRequest(r));
    cmd += " --out " + scene + " && ";
  }
  cmd += "autorvo run " + shellQuote(scene) + " --method " + shellQuote(r.plan.method);
  if (r.plan.family == suite::kFilesFamily && r.plan.seed > 0) cmd += " --seed " + std::to_string(r.plan.seed);
  for (const std::string& s : r.sets) cmd += " --set " + shellQuote(s);
  if (r.duration) cmd += " --duration " + shortNumText(*r.duration);
  cmd += " --out out/" + stem;
  return cmd;
}

std::string suiteRowDir(const std::string& dir, long row) {
  return (fs::path(dir) / "rows" / std::to_string(row)).string();
}

SuiteFolder loadSuiteFolder(const std::string& dir) {
  const fs::path meta_path = fs::path(dir) / "suite.json";
  std::error_code ec;
  if (!fs::is_regular_file(meta_path, ec))
    throw InputErrors({inputError(dir, "", "not a suite folder (no suite.json; make one with `autorvo suite plan` "
                                           "or `autorvo suite run`)")});
  SuiteFolder f;
  f.dir = dir;
  try {
    f.meta = nlohmann::ordered_json::parse(readFile(meta_path.string()));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputErrors({inputError(meta_path.string(), "", std::string("invalid JSON: ") + e.what())});
  }
  if (!f.meta.is_object() || f.meta.value("format", std::string()) != "autorvo-suite")
    throw InputErrors({inputError(meta_path.string(), "/format", "expected \"autorvo-suite\"")});
  if (f.meta.value("format_version", 0) != 1)
    throw InputErrors({inputError(meta_path.string(), "/format_version", "expected 1")});
  checkParameters(f.meta, meta_path.string());
  const std::string plan_path = (fs::path(dir) / "plan.csv").string();
  if (!fs::is_regular_file(plan_path, ec))
    throw InputErrors({inputError(dir, "", "not a suite folder (suite.json without plan.csv)")});
  const CsvTable t = readCsvTable(plan_path, suitePlanColumns(), "a suite plan from `autorvo suite plan`");
  std::vector<InputError> errors;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::vector<std::string>& c = t.rows[i];
    auto bad = [&](const std::string& what) { errors.push_back(inputError(plan_path, "", what, t.lines[i])); };
    SuitePlanRow r;
    try {
      r.plan.row = std::stol(c[0]);
      r.plan.family = c[1];
      r.plan.scene = c[2];
      r.scene_sha256 = c[3];
      r.plan.seed = c[4].empty() ? 0 : std::stoull(c[4]);
      r.plan.label = c[5];
      r.plan.method = c[6];
      r.sets = splitList(c[7]);
      r.agents = c[8].empty() ? 0 : std::stoi(c[8]);
      r.density = c[9].empty() ? 0.0 : std::stod(c[9]);
      r.mix = c[10];
      r.knobs = c[11];
      if (!c[12].empty()) r.duration = std::stod(c[12]);
      r.command = c[13];
    } catch (const std::exception&) {
      bad("a number column does not hold a number");
      continue;
    }
    if (r.plan.row != static_cast<long>(f.rows.size())) {
      bad("row " + c[0] + " out of order (expected " + std::to_string(f.rows.size()) + ")");
      continue;
    }
    f.rows.push_back(std::move(r));
    f.lines.push_back(csvLine(c));
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));
  return f;
}

}  // namespace arvo::cli
