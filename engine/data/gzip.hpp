// gzip (zlib) for outputs that grow with agents x steps: trajectories.csv.gz.
#pragma once
#include <string>

namespace arvo {

/// The gzip file format (RFC 1952) of data, at zlib's level 1..9 (6: zlib's default).
std::string gzipCompress(const std::string& data, int level = 6);
/// True when data starts with gzip's magic bytes (1f 8b).
bool isGzip(const std::string& data);
/// The decompressed content of one or more concatenated gzip members; throws
/// std::runtime_error naming `what` when the data are corrupt or truncated.
std::string gunzip(const std::string& data, const std::string& what);
/// path when that file exists, else path + ".gz" when that one does, else path (so a reader's
/// error names the plain file).
std::string existingPlainOrGz(const std::string& path);

}  // namespace arvo
