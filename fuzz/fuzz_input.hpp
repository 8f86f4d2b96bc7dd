// Shared by the harnesses: fuzz bytes → a temporary file (for loaders that take a path), and a small
// reader that takes typed values off the front of the input.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

namespace stewart::fuzz {

/// A file holding the input, removed when it goes out of scope (one per process and suffix).
class TempFile {
 public:
  TempFile(const std::uint8_t* data, std::size_t size, const std::string& suffix)
      : path_("/tmp/stewart-fuzz-" + std::to_string(::getpid()) + suffix) {
    std::ofstream(path_, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Takes values off the front of the input; zeros once it is used up.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}
  std::uint8_t u8() {
    if (n_ == 0) return 0;
    --n_;
    return *p_++;
  }
  std::uint16_t u16() { return static_cast<std::uint16_t>((u8() << 8) | u8()); }
  const std::uint8_t* rest() const { return p_; }
  std::size_t left() const { return n_; }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
};

}  // namespace stewart::fuzz
