// CITR importer (VCI filtered files). First byte even: the pedestrian file; odd: the vehicle file.
#include <cstddef>
#include <cstdint>

#include "engine/data/import.hpp"
#include "fuzz/fuzz_common.hpp"

extern "C" int AUTORVO_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  fuzz::resetScratch();
  const bool ped = (data[0] & 1) == 0;
  const std::string src = fuzz::put(std::string("citr/trajectories_filtered/vci_f/f_traj_") +
                                        (ped ? "ped" : "veh") + "_filtered.csv",
                                    data + 1, size - 1);
  try {
    fuzz::checkImportedRoundTrip(arvo::importCitr(src, arvo::ImportOptions{}));
  } catch (const arvo::InputErrors& e) {
    for (const arvo::InputError& err : e.errors()) (void)err.format();
  }
  return 0;
}
