// Helpers shared by the hardening tests: corpus manifests, temp dirs, files.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hardening {

namespace fs = std::filesystem;

inline const std::string kSourceDir = AUTORVO_SOURCE_DIR;

/// One manifest line split into whitespace-separated `fields` words and the rest of the line.
struct ManifestLine {
  std::vector<std::string> words;
  std::string rest;
};

/// Reads a manifest (# comments, blank lines skipped): `fields` words then free text.
inline std::vector<ManifestLine> readManifest(const std::string& path, int fields) {
  std::ifstream in(path);
  std::vector<ManifestLine> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    ManifestLine m;
    for (int i = 0; i < fields; ++i) {
      std::string w;
      ls >> w;
      m.words.push_back(w);
    }
    std::getline(ls >> std::ws, m.rest);
    out.push_back(m);
  }
  return out;
}

inline fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("autorvo-hardening-" + name + "-" + std::to_string(static_cast<long>(::getpid())));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Non-hidden regular files in a directory (temporary files of writeFileAtomic start with '.').
inline std::vector<std::string> visibleFiles(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string()[0] != '.') out.push_back(e.path().filename().string());
  return out;
}

}  // namespace hardening
