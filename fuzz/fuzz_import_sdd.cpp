// SDD importer. First byte even: the input is annotations.txt (scale given); odd: the input is
// estimated_scales.yaml read for a fixed valid annotations file.
#include <cstddef>
#include <cstdint>

#include "engine/data/import.hpp"
#include "fuzz/fuzz_common.hpp"

extern "C" int AUTORVO_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  fuzz::resetScratch();
  arvo::ImportOptions o;
  std::string src;
  if ((data[0] & 1) == 0) {
    o.scale = 0.05;
    src = fuzz::put("sdd/deathCircle/video0/annotations.txt", data + 1, size - 1);
  } else {
    src = fuzz::put("sdd/deathCircle/video0/annotations.txt",
                    "0 10 20 30 40 0 0 0 0 \"Pedestrian\"\n0 11 20 31 40 1 0 0 0 \"Pedestrian\"\n"
                    "0 12 20 32 40 2 0 0 0 \"Pedestrian\"\n");
    fuzz::put("sdd/estimated_scales.yaml", data + 1, size - 1);
  }
  try {
    fuzz::checkImportedRoundTrip(arvo::importSdd(src, o));
  } catch (const arvo::InputErrors& e) {
    for (const arvo::InputError& err : e.errors()) (void)err.format();
  }
  return 0;
}
