// Configuration errors: the one place where exceptions are used for expected
// failures (DESIGN.md, Errors). The message always reads
//   FILE:LINE: KEY: what is wrong — what to do
#pragma once

#include <stdexcept>
#include <string>

namespace stewart {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace stewart
