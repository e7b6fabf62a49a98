// DUT importer. First byte % 5 picks the file the input becomes: 0/1 filtered ped/veh, 2/3 raw
// ped/veh (with a valid pixel-per-metre ratio), 4 the ratio file (with a valid raw vehicle file).
#include <cstddef>
#include <cstdint>

#include "engine/data/import.hpp"
#include "fuzz/fuzz_common.hpp"

extern "C" int AUTORVO_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  fuzz::resetScratch();
  const int mode = data[0] % 5;
  const std::uint8_t* d = data + 1;
  const std::size_t n = size - 1;
  static const char* kNames[] = {"trajectories_filtered/f_traj_ped_filtered.csv",
                                 "trajectories_filtered/f_traj_veh_filtered.csv",
                                 "trajectories/f_traj_ped.csv", "trajectories/f_traj_veh.csv"};
  std::string src;
  if (mode < 4) {
    fuzz::put("dut/ratios/f_ratio_pixel2meter.txt", "12.5\n");
    src = fuzz::put(std::string("dut/") + kNames[mode], d, n);
  } else {
    fuzz::put("dut/ratios/f_ratio_pixel2meter.txt", d, n);
    src = fuzz::put("dut/trajectories/f_traj_veh.csv",
                    "id,x_c,y_c,x_fl,y_fl,x_fr,y_fr,x_rr,y_rr,x_rl,y_rl,frame,label\n"
                    "0,400.0,100.0,440.0,85.0,440.0,115.0,360.0,115.0,360.0,85.0,1,veh\n"
                    "0,402.0,100.0,442.0,85.0,442.0,115.0,362.0,115.0,362.0,85.0,2,veh\n");
  }
  arvo::ImportOptions o;
  o.raw = mode >= 2;
  try {
    fuzz::checkImportedRoundTrip(arvo::importDut(src, o));
  } catch (const arvo::InputErrors& e) {
    for (const arvo::InputError& err : e.errors()) (void)err.format();
  }
  return 0;
}
