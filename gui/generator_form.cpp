#include "gui/generator_form.hpp"

#include <algorithm>

namespace arvo::gui {

GeneratorForm::GeneratorForm() { selectFamily(0); }

const GeneratorFamily& GeneratorForm::familyInfo() const {
  return generatorFamilies()[static_cast<std::size_t>(family)];
}

void GeneratorForm::selectFamily(int index) {
  const int n = static_cast<int>(generatorFamilies().size());
  family = std::clamp(index, 0, n - 1);
  const GeneratorFamily& f = familyInfo();
  knobs.clear();
  for (const GeneratorKnob& k : f.knobs) knobs.push_back(k.def);
  agents = f.default_agents;
  custom_mix = false;
  mix.clear();
  for (const AgentType& t : builtinTypes()) {
    double share = 0.0;
    for (const auto& [name, s] : f.default_mix)
      if (name == t.name) share = s;
    mix.emplace_back(t.name, share);
  }
}

GeneratorRequest GeneratorForm::request() const {
  const GeneratorFamily& f = familyInfo();
  GeneratorRequest r;
  r.family = f.name;
  r.seed = seed;
  if (count == Count::Agents) r.agents = agents;
  if (count == Count::Density) r.density = density;
  if (custom_mix)
    for (const auto& [name, share] : mix)
      if (share > 0.0) r.mix.emplace_back(name, share);
  for (std::size_t k = 0; k < f.knobs.size() && k < knobs.size(); ++k)
    if (knobs[k] != f.knobs[k].def) r.knobs.emplace_back(f.knobs[k].name, knobs[k]);
  return r;
}

}  // namespace arvo::gui
