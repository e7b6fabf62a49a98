#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io.hpp"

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
