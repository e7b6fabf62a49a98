// File > New from generator: the dialog's state, built from the generator's family table
// (engine/data/scene_generator.hpp), and the request it makes. Plain C++ (no ImGui): the window only
// draws these fields; tests/gui drives them without a window.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/data/scene_generator.hpp"

namespace arvo::gui {

struct GeneratorForm {
  enum class Count { FamilyDefault, Agents, Density };

  int family = 0;                  ///< index into generatorFamilies()
  std::uint64_t seed = 1;
  Count count = Count::FamilyDefault;
  int agents = 60;                 ///< used with Count::Agents, 1..kGeneratorMaxAgents
  double density = 4.0;            ///< agents per 100 m^2 of the conflict zone (Count::Density)
  bool custom_mix = false;         ///< false: the family's default mix
  /// Share per built-in type in type order (the family's default mix until edited).
  std::vector<std::pair<std::string, double>> mix;
  std::vector<double> knobs;       ///< value per knob of the family, in its order

  GeneratorForm();  ///< the first family with its defaults
  const GeneratorFamily& familyInfo() const;
  /// Selects a family (index into generatorFamilies(), clamped): knobs, mix and the agent count
  /// go back to that family's defaults; seed and count mode stay.
  void selectFamily(int index);
  /// The request: the knobs and the mix only where they differ from the family's defaults, so
  /// the scene's reproduce command stays short.
  GeneratorRequest request() const;
};

}  // namespace arvo::gui
