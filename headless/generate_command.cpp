// `autorvo generate`: a scene from one of the generator's families (docs/generator.md).
#include "headless/generate_command.hpp"

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "autorvo/registry.hpp"
#include "engine/core/io.hpp"
#include "engine/data/scene_generator.hpp"
#include "headless/cli.hpp"

namespace arvo::cli {

namespace {

[[noreturn]] void invalid(const std::string& option, const std::string& message) {
  InputError e;
  e.file = "command line";
  e.pointer = option;
  e.message = message;
  throw InputErrors({e});
}

/// "name=value" with a number for value (NaN is left to the generator's range check).
std::pair<std::string, double> namedNumber(const std::string& text, const std::string& option) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw UsageError(option + " expects name=value, got '" + text + "'");
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || errno == ERANGE)
    invalid(option + " " + name, "expected a number, got '" + value + "'");
  return {name, v};
}

int listFamilies(bool json) {
  const auto& families = generatorFamilies();
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (const GeneratorFamily& f : families) {
      nlohmann::json knobs = nlohmann::json::array();
      for (const GeneratorKnob& k : f.knobs)
        knobs.push_back({{"name", k.name}, {"unit", k.unit}, {"doc", k.doc}, {"default", k.def},
                         {"min", k.lo}, {"max", k.hi}, {"integer", k.integer}});
      nlohmann::json mix = nlohmann::json::object();
      for (const auto& [type, share] : f.default_mix) mix[type] = share;
      out.push_back({{"name", f.name}, {"doc", f.doc}, {"has_obstacles", f.has_obstacles},
                     {"default_agents", f.default_agents}, {"default_mix", mix},
                     {"knobs", knobs}});
    }
    std::cout << out.dump(2) << "\n";
    return kOk;
  }
  for (const GeneratorFamily& f : families) {
    std::string mix;
    for (const auto& [type, share] : f.default_mix) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s%s=%g", mix.empty() ? "" : ",", type.c_str(), share);
      mix += buf;
    }
    std::printf("%s%s\n  %s\n  default: %d agents, --mix %s\n", f.name.c_str(),
                f.has_obstacles ? "" : " (no obstacles)", f.doc.c_str(), f.default_agents,
                mix.c_str());
    for (const GeneratorKnob& k : f.knobs) {
      const std::string unit = k.unit == "1" ? "" : " " + k.unit;
      std::printf("  --knob %s=%g  (%s in [%g, %g]%s) %s\n", k.name.c_str(), k.def,
                  k.integer ? "integer" : "number", k.lo, k.hi, unit.c_str(), k.doc.c_str());
    }
    std::printf("\n");
  }
  std::printf("--density D: agents per 100 m^2 of the family's conflict zone (every agent starts in "
              "it or crosses it); see docs/generator.md.\n");
  return kOk;
}

int generate(const GenerateCommand& opt) {
  if (opt.list) return listFamilies(opt.json);
  if (opt.family.empty()) throw UsageError("generate: give a FAMILY (see autorvo generate --list)");
  if (!opt.seed) throw UsageError("generate: --seed is required (scenes are a function of it)");
  if (opt.out.empty()) throw UsageError("generate: --out SCENE.json is required");
  GeneratorRequest req;
  req.family = opt.family;
  req.seed = *opt.seed;
  req.agents = opt.agents;
  req.density = opt.density;
  req.method = opt.method;
  if (!opt.mix.empty()) {
    std::size_t begin = 0;
    while (begin <= opt.mix.size()) {
      const std::size_t comma = std::min(opt.mix.find(',', begin), opt.mix.size());
      req.mix.push_back(namedNumber(opt.mix.substr(begin, comma - begin), "--mix"));
      begin = comma + 1;
    }
  }
  for (const std::string& k : opt.knobs) req.knobs.push_back(namedNumber(k, "--knob"));
  if (!MethodRegistry::instance().find(req.method)) {
    std::string known;
    for (const auto& m : MethodRegistry::instance().all()) known += (known.empty() ? "" : ", ") + m.name;
    invalid("--method", "unknown method '" + req.method + "' (expected one of: " + known + ")");
  }
  const GeneratedScene g = generateScene(req);
  writeFileAtomic(opt.out, g.json);
  if (!opt.quiet)
    std::printf("generate: %s: %zu agents, %zu obstacles, %.0f s; conflict zone %.0f m^2 "
                "(%.2f per 100 m^2); wrote %s\n",
                g.scene.name.c_str(), g.scene.agents.size(), g.scene.obstacles.size(),
                g.scene.duration, g.zone_area, g.density, opt.out.c_str());
  return kOk;
}

}  // namespace

void GenerateCommand::add(CLI::App& app) {
  cmd = app.add_subcommand("generate",
                           "write a randomised, valid scene of a family (see generate --list)");
  cmd->add_option("family", family, "scene family (autorvo generate --list)");
  cmd->add_option("--seed", seed, "random seed: the scene is a function of it and the options");
  cmd->add_option("--agents", agents, "number of agents (default: from --density, else the family's)");
  cmd->add_option("--density", density, "agents per 100 m^2 of the family's conflict zone");
  cmd->add_option("--mix", mix, "type shares, e.g. car=0.3,tricycle=0.2,bicycle=0.2,pedestrian=0.3");
  cmd->add_option("--knob", knobs, "family knob name=value (repeatable; see --list)");
  cmd->add_option("--out", out, "scene JSON to write (atomically)");
  cmd->add_option("--method", method, "navigation method written to the scene")->capture_default_str();
  cmd->add_flag("--list", list, "describe the families and their knobs");
  cmd->add_flag("--json", json, "with --list: as JSON");
  cmd->add_flag("--quiet,-q", quiet, "print nothing but errors");
}

int GenerateCommand::dispatch() const {
  if (cmd == nullptr || !*cmd) return -1;
  return generate(*this);
}

}  // namespace arvo::cli
