// Shared helpers of the importer fuzz targets: the importers take paths, so each input is written
// to a file inside a private scratch tree (one per process) laid out like the real dataset.
#pragma once
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/data/import.hpp"
#include "engine/core/scene.hpp"
#include "engine/data/tracks.hpp"
#include "engine/data/trajectory_csv.hpp"

// tests/hardening replays the corpora through these same harnesses under its own entry names.
#ifndef AUTORVO_FUZZ_ENTRY
#define AUTORVO_FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif

namespace fuzz {

/// A broken invariant: print and abort (libFuzzer saves the input as a crash).
[[noreturn]] inline void fail(const char* what, const std::exception& e) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n%s\n", what, e.what());
  std::abort();
}

inline const std::filesystem::path& scratch() {
  struct Dir {
    std::filesystem::path path;
    Dir() {
      path = std::filesystem::temp_directory_path() /
             ("autorvo-fuzz-" + std::to_string(static_cast<long>(::getpid())));
      std::filesystem::remove_all(path);
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

/// What `autorvo import` writes next must load again as a trajectories CSV and group into tracks.
inline void checkImportedRoundTrip(const arvo::ImportedTracks& tracks) {
  std::string csv = arvo::trajectoryCsvHeader(false) + "\n";
  for (const arvo::TrajectoryRow& r : arvo::tracksToRows(tracks.tracks)) {
    csv += arvo::formatTrajectoryRow(r, false);
    csv += '\n';
  }
  try {
    (void)arvo::groupTracks(arvo::parseTrajectoryCsv(csv, "imported.csv"), "imported.csv");
    (void)arvo::parseTracksMeta(arvo::tracksMetaToJson(tracks.meta), "imported.meta.json");
  } catch (const arvo::InputErrors& e) {
    fail("imported tracks do not load again", e);
  }
}

/// Empties the scratch tree (files of the previous input must not leak into this one).
inline void resetScratch() {
  for (const auto& e : std::filesystem::directory_iterator(scratch())) std::filesystem::remove_all(e.path());
}

inline std::string put(const std::string& relative, const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = scratch() / relative;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

inline std::string put(const std::string& relative, const std::string& text) {
  return put(relative, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace fuzz
