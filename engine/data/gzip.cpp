#include "engine/data/gzip.hpp"

#include <zlib.h>

#include <filesystem>
#include <stdexcept>

namespace arvo {

std::string gzipCompress(const std::string& data, int level) {
  z_stream z{};
  // windowBits 15 + 16: a gzip header and trailer instead of zlib's.
  if (deflateInit2(&z, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("gzip: deflateInit2 failed");
  std::string out;
  out.resize(deflateBound(&z, static_cast<uLong>(data.size())) + 64);
  // uInt counts: feed and drain in chunks below 4 GiB.
  constexpr std::size_t kChunk = std::size_t(1) << 30;
  std::size_t in_done = 0, out_done = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    const std::size_t in_n = std::min(kChunk, data.size() - in_done);
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + in_done));
    z.avail_in = static_cast<uInt>(in_n);
    if (out.size() - out_done < 64) out.resize(out.size() * 2);
    const std::size_t out_n = std::min(kChunk, out.size() - out_done);
    z.next_out = reinterpret_cast<Bytef*>(&out[out_done]);
    z.avail_out = static_cast<uInt>(out_n);
    const bool last = in_done + in_n == data.size();
    rc = deflate(&z, last ? Z_FINISH : Z_NO_FLUSH);
    if (rc == Z_STREAM_ERROR) {
      deflateEnd(&z);
      throw std::runtime_error("gzip: deflate failed");
    }
    in_done += in_n - z.avail_in;
    out_done += out_n - z.avail_out;
  }
  deflateEnd(&z);
  out.resize(out_done);
  return out;
}

bool isGzip(const std::string& data) {
  return data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f &&
         static_cast<unsigned char>(data[1]) == 0x8b;
}

std::string gunzip(const std::string& data, const std::string& what) {
  std::string out;
  std::size_t in_done = 0;
  char buf[1 << 16];
  while (in_done < data.size()) {  // one pass per gzip member (cat a.gz b.gz is valid gzip)
    z_stream z{};
    if (inflateInit2(&z, 15 + 16) != Z_OK) throw std::runtime_error(what + ": inflateInit2 failed");
    int rc = Z_OK;
    while (rc != Z_STREAM_END) {
      const std::size_t in_n = std::min<std::size_t>(std::size_t(1) << 30, data.size() - in_done);
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + in_done));
      z.avail_in = static_cast<uInt>(in_n);
      z.next_out = reinterpret_cast<Bytef*>(buf);
      z.avail_out = sizeof buf;
      rc = inflate(&z, Z_NO_FLUSH);
      in_done += in_n - z.avail_in;
      out.append(buf, sizeof buf - z.avail_out);
      if (rc == Z_STREAM_END) break;
      if (rc != Z_OK || (in_done == data.size() && z.avail_out != 0)) {
        const std::string why = rc == Z_OK || rc == Z_BUF_ERROR ? "truncated gzip data"
                                : z.msg                         ? std::string("corrupt gzip data: ") + z.msg
                                                                : "corrupt gzip data";
        inflateEnd(&z);
        throw std::runtime_error(what + ": " + why);
      }
    }
    inflateEnd(&z);
    // Trailing zero padding after the last member is tolerated (as gzip -d does).
    if (data.find_first_not_of('\0', in_done) == std::string::npos) break;
  }
  return out;
}

std::string existingPlainOrGz(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return path;
  if (std::filesystem::exists(path + ".gz", ec)) return path + ".gz";
  return path;
}

}  // namespace arvo
