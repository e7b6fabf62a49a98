#include "engine/data/run_folder.hpp"

#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "engine/core/build_info.hpp"
#include "engine/core/io.hpp"
#include "engine/data/gzip.hpp"

namespace fs = std::filesystem;

namespace arvo {

nlohmann::json resolvedParamsJson(const ParamSet& params) {
  nlohmann::json j = nlohmann::json::object();
  for (const ParamSpec& s : ParamTable::instance().all()) {
    switch (s.kind) {
      case ParamKind::Real: j[s.name] = params.get(s.name); break;
      case ParamKind::Int: j[s.name] = params.getInt(s.name); break;
      case ParamKind::Bool: j[s.name] = params.getBool(s.name); break;
      case ParamKind::Choice: j[s.name] = params.getChoice(s.name); break;
    }
  }
  return j;
}

nlohmann::json runJson(const RunMetadata& m) {
  return nlohmann::json{
      {"seed", m.seed},
      {"scene", m.scene},
      {"scene_sha256", m.scene_sha256},
      {"scene_name", m.scene_name},
      {"method", m.method},
      {"params", resolvedParamsJson(m.params)},
      {"dt", m.dt},
      {"control_interval", m.control_interval},
      {"steps", m.steps},
      {"duration", m.duration},
      {"threads", m.threads},
      {"record_every", m.record_every},
      {"version", buildVersion()},
      {"build_type", buildType()},
      {"command", m.command},
      {"assets", m.assets},
  };
}

void writeRunFolder(const std::string& dir, const RunFolder& f) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error("cannot create the run folder '" + dir + "': " +
                             (ec ? ec.message() : std::string("not a directory")));
  const fs::path d(dir);
  if (!f.scene_json.empty()) writeFileAtomic((d / "scene.json").string(), f.scene_json);
  if (f.write_trajectories) {
    const fs::path plain = d / "trajectories.csv";
    const fs::path gz = d / "trajectories.csv.gz";
    writeFileAtomic((f.compress ? gz : plain).string(),
                    f.compress ? gzipCompress(f.trajectories_csv) : f.trajectories_csv);
    // Readers take the plain file when both exist: a previous run's other form must not remain.
    fs::remove(f.compress ? plain : gz, ec);
  }
  writeFileAtomic((d / "run.json").string(), f.run.dump(2) + "\n");
  writeFileAtomic((d / "metrics.json").string(), f.metrics.dump(2) + "\n");
}

}  // namespace arvo
