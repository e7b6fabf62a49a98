#include "engine/core/io.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <openssl/evp.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>

namespace arvo {

namespace {

std::runtime_error ioError(const std::string& what, const std::string& path, int err) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(err));
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

bool isStaleTemporary(const std::string& name, long self_pid, double age_s) {
  // .NAME.tmp.PID: hidden, a non-empty NAME, and only digits after the last ".tmp.".
  const std::string::size_type at = name.rfind(".tmp.");
  if (name.size() < 2 || name[0] != '.' || at == std::string::npos || at < 2) return false;
  const std::string digits = name.substr(at + 5);
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return false;
  const long pid = std::stol(digits);
  if (pid <= 0 || pid == self_pid) return false;
  // A folder shared with other hosts (NFS under Slurm) can hold a live writer's file whose PID
  // means nothing here: a writer touches its file as it writes, so only an untouched one counts.
  if (age_s < kStaleTemporaryAgeS) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

std::size_t removeStaleTemporaries(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return 0;
  const long self = static_cast<long>(::getpid());
  const std::time_t now = std::time(nullptr);
  std::size_t removed = 0;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() < 7 || name[0] != '.' || name.find(".tmp.") == std::string::npos) continue;
    struct stat st {};
    if (::fstatat(::dirfd(d), name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode))
      continue;
    const double age = std::difftime(now, st.st_mtime);
    if (isStaleTemporary(name, self, age) && ::unlinkat(::dirfd(d), name.c_str(), 0) == 0)
      ++removed;
  }
  ::closedir(d);
  return removed;
}

void writeFileAtomic(const std::string& path, const std::string& data) {
  const std::string::size_type slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash == 0 ? 1 : slash);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  if (name.empty()) throw std::runtime_error("cannot write '" + path + "': not a file name");
  // Same directory as the target, so rename() stays within one file system and is atomic.
  const std::string tmp = (dir == "/" ? std::string("/") : dir + "/") + "." + name + ".tmp." +
                          std::to_string(static_cast<long>(::getpid()));

  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    throw ioError("cannot write '" + path + "': cannot create temporary file", tmp, err);
  }
  auto fail = [&](const char* step) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    return ioError(std::string("cannot write '") + path + "': " + step, tmp, err);
  };
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw fail("write failed on");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) throw fail("fsync failed on");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw ioError("cannot write '" + path + "': close failed on", tmp, err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw ioError("cannot write: rename of '" + tmp + "' failed onto", path, err);
  }
  // Leftovers of killed writers: looked for on this process's first write to each folder only
  // (a frames folder gets thousands of writes).
  {
    static std::mutex mutex;
    static std::set<std::string> cleaned;
    std::lock_guard<std::mutex> lock(mutex);
    if (cleaned.insert(dir).second) removeStaleTemporaries(dir);
  }
  // Persist the directory entry too; failure here leaves a complete file, so it is not an error.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

std::string readFile(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw ioError("cannot read", path, errno);
  std::string out;
  char buf[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buf, 1, sizeof(buf), f.get());
    out.append(buf, n);
    if (n < sizeof(buf)) {
      if (std::ferror(f.get())) throw ioError("cannot read", path, errno ? errno : EIO);
      break;
    }
  }
  return out;
}

std::string sha256Hex(const std::string& bytes) {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1 ||
      EVP_DigestUpdate(ctx.get(), bytes.data(), bytes.size()) != 1 ||
      EVP_DigestFinal_ex(ctx.get(), digest, &len) != 1)
    throw std::runtime_error("sha256Hex: OpenSSL digest failed");
  static const char* hex = "0123456789abcdef";
  std::string out;
  out.reserve(2 * len);
  for (unsigned int i = 0; i < len; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 0xF];
  }
  return out;
}

}  // namespace arvo
