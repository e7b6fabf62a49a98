#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "autorvo/registry.hpp"
#include "engine/core/io.hpp"
#include "engine/data/param_file.hpp"
#include "headless/cli.hpp"

namespace arvo::cli {

void printInputErrors(const InputErrors& e) {
  for (const InputError& err : e.errors()) std::cerr << err.format() << "\n";
  std::cerr << e.errors().size() << " error" << (e.errors().size() == 1 ? "" : "s")
            << " found\n";
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  return "unknown";
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

namespace {

std::string resolveScenePath(const std::string& recorded, const std::string& run_dir) {
  namespace fs = std::filesystem;
  if (recorded.empty()) return recorded;
  if (fs::exists(recorded)) return recorded;
  if (fs::path(recorded).is_relative()) {
    for (fs::path dir = fs::absolute(run_dir); !dir.empty() && dir != dir.root_path();
         dir = dir.parent_path()) {
      if (fs::exists(dir / recorded)) return (dir / recorded).string();
    }
  }
  return recorded;
}

}  // namespace

Scene loadRecordedScene(const nlohmann::json& run, const std::string& run_json,
                        const std::string& run_dir, std::vector<AgentType>& base_types) {
  const std::string recorded = run.value("scene", std::string());
  const std::string path = resolveScenePath(recorded, run_dir);
  if (path.empty() || !std::filesystem::exists(path)) {
    InputError e;
    e.file = run_json;
    e.pointer = "/scene";
    e.message = "names the scene '" + recorded +
                "', which does not exist from here (run from the folder the run was started in)";
    throw InputErrors({e});
  }
  const std::string assets = run.value("assets", std::string("built-in"));
  base_types = assets == "built-in" ? builtinTypes() : loadTypesFromDirectory(assets);
  Scene scene = loadScene(path, base_types);
  if (run.contains("scene_sha256") && run["scene_sha256"] != sha256Hex(readFile(path)))
    std::cerr << "autorvo: warning: " << path
              << " changed since the run; goals, obstacles and types come from the current file\n";
  return scene;
}

Scene loadSceneWithOverrides(const SceneOptions& opt, std::vector<AgentType>& base_types) {
  base_types = opt.assets_dir.empty() ? builtinTypes() : loadTypesFromDirectory(opt.assets_dir);
  Scene scene = loadScene(opt.scene_path, base_types);
  std::vector<InputError> errors;
  auto fail = [&](const std::string& where, const std::string& msg) {
    InputError e;
    e.file = "command line";
    e.pointer = where;
    e.message = msg;
    errors.push_back(e);
  };
  if (!opt.method.empty()) scene.method = opt.method;
  if (!MethodRegistry::instance().find(scene.method)) {
    std::string known;
    for (const auto& m : MethodRegistry::instance().all()) known += (known.empty() ? "" : ", ") + m.name;
    InputError e;
    e.file = opt.method.empty() ? scene.path : "command line";
    e.pointer = opt.method.empty() ? "/method" : "--method";
    e.message = "unknown method '" + scene.method + "' (expected one of: " + known + ")";
    errors.push_back(e);
  }
  if (opt.seed) scene.seed = *opt.seed;
  if (opt.duration) {
    if (!(*opt.duration > 0.0) || !std::isfinite(*opt.duration))
      fail("--duration", "expected a positive number of seconds");
    else
      scene.duration = *opt.duration;
  }
  if (!opt.params_file.empty()) applyParamFile(opt.params_file, scene.params);
  for (const std::string& kv : opt.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("--set expects key=value, got '" + kv + "'");
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    if (!ParamTable::instance().find(key)) {
      fail("--set " + key, "unknown parameter (did you mean '" +
                               ParamTable::instance().nearest(key) + "'?)");
      continue;
    }
    if (auto err = scene.params.setFromString(key, value)) fail("--set " + key, *err);
  }
  if (!errors.empty()) throw InputErrors(std::move(errors));
  return scene;
}

int validateCommand(const SceneOptions& opt) {
  std::vector<AgentType> types;
  Scene scene = loadSceneWithOverrides(opt, types);
  std::cout << opt.scene_path << ": ok (" << scene.agents.size() << " agents, "
            << scene.obstacles.size() << " obstacles, " << scene.types.size()
            << " types, method " << scene.method << ")\n";
  return kOk;
}

int listMethodsCommand() {
  for (const auto& m : MethodRegistry::instance().all())
    std::cout << std::left << std::setw(10) << m.name << " " << m.description << "\n";
  return kOk;
}

int listParamsCommand(bool json) {
  const auto& specs = ParamTable::instance().all();
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    const ParamSet defaults = ParamSet::defaults();
    for (const ParamSpec& s : specs) {
      nlohmann::json j{{"name", s.name}, {"default", defaults.toString(s.name)},
                       {"units", s.units}, {"doc", s.doc}};
      if (s.kind == ParamKind::Real || s.kind == ParamKind::Int) {
        j["min"] = s.min;
        j["max"] = s.max;
      }
      if (s.kind == ParamKind::Choice) j["choices"] = s.choices;
      j["kind"] = s.kind == ParamKind::Real ? "real" : s.kind == ParamKind::Int ? "int"
                  : s.kind == ParamKind::Bool ? "bool" : "choice";
      out.push_back(j);
    }
    std::cout << out.dump(2) << "\n";
    return kOk;
  }
  const ParamSet defaults = ParamSet::defaults();
  for (const ParamSpec& s : specs) {
    std::string range;
    if (s.kind == ParamKind::Choice) {
      for (const auto& c : s.choices) range += (range.empty() ? "" : "|") + c;
    } else if (s.kind == ParamKind::Bool) {
      range = "true|false";
    } else {
      char buf[64];
      std::snprintf(buf, sizeof buf, "[%g, %g]", s.min, s.max);
      range = buf;
    }
    std::cout << std::left << std::setw(32) << s.name << " " << std::setw(10)
              << defaults.toString(s.name) << " " << std::setw(18) << range << " "
              << std::setw(6) << s.units << " " << s.doc << "\n";
  }
  return kOk;
}

int schemaCommand() {
  std::cout << sceneJsonSchema() << "\n";
  return kOk;
}

}  // namespace arvo::cli
