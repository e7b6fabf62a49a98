// Output helpers: atomic file writes, SHA-256, trajectories CSV.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace arvo {

/// Writes `data` to path via a temporary file in the same directory + fsync + rename, so a reader
/// sees either the old file or the complete new one. Throws std::runtime_error on failure.
/// The first write of a process to a folder also removes the temporaries that killed writers left
/// there (removeStaleTemporaries).
void writeFileAtomic(const std::string& path, const std::string& data);

/// A temporary of writeFileAtomic is stale when its writer's PID no longer exists and the file was
/// not modified for this long (s).
inline constexpr double kStaleTemporaryAgeS = 60.0;
/// True for `.NAME.tmp.PID` with PID neither self_pid nor a running process, age_s old or more.
bool isStaleTemporary(const std::string& name, long self_pid, double age_s);
/// Removes the stale temporaries (isStaleTemporary) among the regular files of dir; returns how
/// many. Never throws: a folder that cannot be read is left as it is.
std::size_t removeStaleTemporaries(const std::string& dir);
/// Reads a whole file; throws std::runtime_error naming the file when it cannot be read.
std::string readFile(const std::string& path);
/// Lower-case hex SHA-256 of the bytes.
std::string sha256Hex(const std::string& bytes);

}  // namespace arvo
