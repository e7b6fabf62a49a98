#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/io.hpp"

using namespace arvo;
namespace fs = std::filesystem;

namespace {

/// A fresh empty directory under the system temp dir, removed at scope exit.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "arvo_io_test_XXXXXX").string();
    REQUIRE(::mkdtemp(tmpl.data()) != nullptr);
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    return out;
  }
};

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("sha256Hex matches the FIPS 180-2 test vectors") {
  CHECK(sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256Hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha256Hex(std::string("a\0b", 3)) != sha256Hex("a"));
}

TEST_CASE("writeFileAtomic creates, then replaces, and leaves no temporary file") {
  TempDir dir;
  const std::string file = (dir.path / "out.json").string();
  writeFileAtomic(file, "first");
  CHECK(readFile(file) == "first");
  writeFileAtomic(file, "second, longer than the first");
  CHECK(readFile(file) == "second, longer than the first");
  writeFileAtomic(file, "");
  CHECK(readFile(file).empty());
  CHECK(dir.entries() == std::vector<std::string>{"out.json"});
}

TEST_CASE("writeFileAtomic and readFile keep binary data intact") {
  TempDir dir;
  std::string data;
  for (int i = 0; i < 200000; ++i) data += static_cast<char>(i % 256);
  const std::string file = (dir.path / "blob.bin").string();
  writeFileAtomic(file, data);
  CHECK(readFile(file) == data);
}

TEST_CASE("writeFileAtomic works with a bare relative file name") {
  TempDir dir;
  const fs::path old = fs::current_path();
  fs::current_path(dir.path);
  writeFileAtomic("relative.txt", "here");
  fs::current_path(old);
  CHECK(readFile((dir.path / "relative.txt").string()) == "here");
  CHECK(dir.entries() == std::vector<std::string>{"relative.txt"});
}

TEST_CASE("writeFileAtomic failures name the path and the system error") {
  TempDir dir;
  const std::string missing_dir = (dir.path / "no_such_dir" / "x.txt").string();
  const std::string msg = messageOf([&] { writeFileAtomic(missing_dir, "x"); });
  CHECK(msg.find(missing_dir) != std::string::npos);
  CHECK(msg.find("No such file or directory") != std::string::npos);

  // Renaming onto a directory fails after the temporary was written: it must be removed.
  const fs::path target = dir.path / "a_directory";
  fs::create_directory(target);
  const std::string msg2 = messageOf([&] { writeFileAtomic(target.string(), "x"); });
  CHECK(msg2.find(target.string()) != std::string::npos);
  CHECK(msg2.find("directory") != std::string::npos);
  CHECK(dir.entries() == std::vector<std::string>{"a_directory"});
}

TEST_CASE("readFile failures name the file") {
  TempDir dir;
  const std::string missing = (dir.path / "missing.json").string();
  const std::string msg = messageOf([&] { (void)readFile(missing); });
  CHECK(msg.find(missing) != std::string::npos);
  CHECK(msg.find("No such file or directory") != std::string::npos);
  const std::string msg2 = messageOf([&] { (void)readFile(dir.path.string()); });
  CHECK(msg2.find(dir.path.string()) != std::string::npos);
}

namespace {

/// A PID that belonged to a process that has exited (and been reaped).
long deadPid() {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return static_cast<long>(pid);
}

void touchFile(const fs::path& p, double age_s) {
  std::ofstream(p) << "partial";
  const auto when = fs::file_time_type::clock::now() -
                    std::chrono::duration_cast<fs::file_time_type::duration>(
                        std::chrono::duration<double>(age_s));
  fs::last_write_time(p, when);
}

}  // namespace

TEST_CASE("writeFileAtomic removes the temporaries of killed writers from its folder") {
  TempDir dir;
  const long dead = deadPid();
  const std::string parent = std::to_string(::getppid());
  const std::string stale = ".trajectories.csv.tmp." + std::to_string(dead);
  touchFile(dir.path / stale, 120);                                  // dead writer, untouched
  touchFile(dir.path / (".run.json.tmp." + std::to_string(dead)), 1);  // dead, but just written
  touchFile(dir.path / (".metrics.json.tmp." + parent), 120);          // writer still running
  touchFile(dir.path / ("notes.tmp." + std::to_string(dead)), 120);    // not hidden: not ours
  touchFile(dir.path / ".x.tmp.12ab", 120);                            // not a PID
  CHECK(isStaleTemporary(stale, ::getpid(), 120));
  CHECK_FALSE(isStaleTemporary(stale, dead, 120));  // our own PID: a write in progress
  CHECK_FALSE(isStaleTemporary(stale, ::getpid(), 1));
  CHECK_FALSE(isStaleTemporary(".tmp." + std::to_string(dead), ::getpid(), 120));

  writeFileAtomic((dir.path / "out.txt").string(), "x");
  auto names = dir.entries();
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{".metrics.json.tmp." + parent,
                                          ".run.json.tmp." + std::to_string(dead), ".x.tmp.12ab",
                                          "notes.tmp." + std::to_string(dead), "out.txt"});
  CHECK(removeStaleTemporaries(dir.path.string()) == 0);
  CHECK(removeStaleTemporaries((dir.path / "missing").string()) == 0);
}
