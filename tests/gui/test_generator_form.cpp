// File > New from generator without a window: the form built from the family table, the request
// it makes, and the generated scene as a new untitled document.
#include <doctest/doctest.h>
#include <unistd.h>

#include <filesystem>

#include "gui/editor_model.hpp"
#include "gui/generator_form.hpp"

namespace fs = std::filesystem;
using namespace arvo;
using namespace arvo::gui;

TEST_CASE("generator form: every family's knobs at their defaults, and a request without them") {
  GeneratorForm form;
  const auto& families = generatorFamilies();
  for (int i = 0; i < static_cast<int>(families.size()); ++i) {
    form.selectFamily(i);
    const GeneratorFamily& f = families[static_cast<std::size_t>(i)];
    CHECK(form.familyInfo().name == f.name);
    REQUIRE(form.knobs.size() == f.knobs.size());
    for (std::size_t k = 0; k < f.knobs.size(); ++k) CHECK(form.knobs[k] == f.knobs[k].def);
    CHECK(form.agents == f.default_agents);
    const GeneratorRequest r = form.request();
    CHECK(r.family == f.name);
    CHECK(r.knobs.empty());  // defaults are left out: the reproduce command stays short
    CHECK(r.mix.empty());
    CHECK(r.agents == 0);
    CHECK(r.density == 0.0);
  }
  form.selectFamily(999);  // clamped
  CHECK(form.family == static_cast<int>(families.size()) - 1);
}

TEST_CASE("generator form: edited knobs, counts and mix go into the request") {
  GeneratorForm form;
  form.selectFamily(0);
  REQUIRE(form.familyInfo().name == "open-square");
  form.seed = 12;
  form.knobs[0] = 3;  // directions
  form.count = GeneratorForm::Count::Density;
  form.density = 2.5;
  form.custom_mix = true;
  for (auto& [name, share] : form.mix) share = name == "pedestrian" ? 1.0 : 0.0;
  GeneratorRequest r = form.request();
  CHECK(r.seed == 12);
  CHECK(r.density == 2.5);
  CHECK(r.agents == 0);
  REQUIRE(r.knobs.size() == 1);
  CHECK(r.knobs[0].first == "directions");
  CHECK(r.knobs[0].second == 3.0);
  REQUIRE(r.mix.size() == 1);
  CHECK(r.mix[0].first == "pedestrian");
  CHECK(generatorCommand(r) ==
        "autorvo generate open-square --seed 12 --density 2.5 --mix pedestrian=1 --knob directions=3");
  form.count = GeneratorForm::Count::Agents;
  form.agents = 17;
  r = form.request();
  CHECK(r.agents == 17);
  CHECK(r.density == 0.0);
  // A new family resets knobs, mix and count, and keeps the seed.
  form.selectFamily(1);
  CHECK_FALSE(form.custom_mix);
  CHECK(form.request().knobs.empty());
  CHECK(form.seed == 12);
}

TEST_CASE("editor: New from generator makes an untitled, unsaved document with fresh history") {
  Editor ed;
  ed.addAgent("car", {0, 0});
  REQUIRE(ed.canUndo());
  GeneratorForm form;
  form.selectFamily(0);
  form.seed = 5;
  form.count = GeneratorForm::Count::Agents;
  form.agents = 30;
  ed.newFromGenerator(form.request());
  CHECK(ed.scene().name == "open-square-s5");
  CHECK(ed.scene().agents.size() == 30);
  CHECK(ed.path().empty());
  CHECK(ed.dirty());  // nothing saved it yet: New, Open and Quit ask first
  CHECK_FALSE(ed.canUndo());
  CHECK_FALSE(ed.canRedo());
  CHECK(ed.validate().empty());
  CHECK(sceneToJson(ed.scene()) == generateSceneJson(form.request()));
  // Save needs a path; Save As writes it and the document is clean.
  CHECK_THROWS(ed.save());
  const fs::path dir = fs::temp_directory_path() / ("autorvo-gui-gen-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ed.save((dir / "sq.json").string());
  CHECK_FALSE(ed.dirty());
  // A bad request keeps the document and names the option.
  GeneratorRequest bad = form.request();
  bad.knobs = {{"directions", 9}};
  try {
    ed.newFromGenerator(bad);
    FAIL("expected InputErrors");
  } catch (const InputErrors& e) {
    CHECK(e.errors().front().pointer == "--knob directions");
  }
  CHECK(ed.scene().name == "open-square-s5");
  CHECK_FALSE(ed.dirty());
  fs::remove_all(dir);
}
