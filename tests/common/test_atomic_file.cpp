#include "common/atomic_file.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unistd.h>

using namespace stewart;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("atomic write replaces the file, a failed write leaves the old one intact") {
  char dir[] = "/tmp/stewart-atomic-XXXXXX";
  REQUIRE(mkdtemp(dir));
  const std::string path = std::string(dir) + "/out.txt";
  CHECK(writeFileAtomically(path, "first").empty());
  CHECK(writeFileAtomically(path, "second").empty());
  CHECK(slurp(path) == "second");
  const std::string err = writeFileAtomically(std::string(dir) + "/missing/out.txt", "x");
  CHECK(err.find("missing/out.txt") != std::string::npos);
  CHECK(slurp(path) == "second");
  std::remove(path.c_str());
  ::rmdir(dir);
}
