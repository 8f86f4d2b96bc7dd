// The robust losses of the identification (issue K2) and their names in configuration files.
// Apart from identification.hpp so that a configuration reader (daemon/config.cpp, fuzz/) needs no solver.
#pragma once

#include <string>

namespace stewart {

/// Robust loss on the σ-normalised pose residual u = |W·δX_r| / s (s: robust scale).
enum class RobustLoss { None, Huber, Cauchy };
const char* toString(RobustLoss l);
/// "none", "huber", "cauchy"; false for anything else.
bool parseRobustLoss(const std::string& text, RobustLoss& out);

}  // namespace stewart
