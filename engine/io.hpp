// Output helpers: atomic file writes, SHA-256, trajectories CSV.
#pragma once
#include <string>
#include <vector>

namespace arvo {

/// Writes `data` to path via a temporary file in the same directory + fsync + rename, so a reader
/// sees either the old file or the complete new one. Throws std::runtime_error on failure.
void writeFileAtomic(const std::string& path, const std::string& data);
/// Reads a whole file; throws std::runtime_error naming the file when it cannot be read.
std::string readFile(const std::string& path);
/// Lower-case hex SHA-256 of the bytes.
std::string sha256Hex(const std::string& bytes);

}  // namespace arvo
