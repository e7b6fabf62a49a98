// Scene JSON loader: parseScene must either return a valid scene or throw InputErrors; a valid
// scene must build a world. Anything else (other exceptions, crashes, sanitizer reports) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_common.hpp"

#include "engine/core/scene.hpp"

extern "C" int AUTORVO_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const std::vector<arvo::AgentType> types = arvo::builtinTypes();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const arvo::Scene scene = arvo::parseScene(text, "fuzz.json", types);
    // A valid scene must round-trip and build a world (what the CLI does next with it).
    try {
      (void)arvo::parseScene(arvo::sceneToJson(scene), "fuzz-roundtrip.json", types);
    } catch (const arvo::InputErrors& e) {
      fuzz::fail("a valid scene does not load again after sceneToJson", e);
    }
    if (scene.agents.size() <= 256) (void)arvo::makeWorld(scene, 1);
  } catch (const arvo::InputErrors& e) {
    for (const arvo::InputError& err : e.errors()) (void)err.format();
  }
  return 0;
}
