#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "autorvo/registry.hpp"
#include "engine/param_file.hpp"
#include "headless/cli.hpp"

namespace arvo::cli {

void printInputErrors(const InputErrors& e) {
  for (const InputError& err : e.errors()) std::cerr << err.format() << "\n";
  std::cerr << e.errors().size() << " error" << (e.errors().size() == 1 ? "" : "s")
            << " found\n";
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
