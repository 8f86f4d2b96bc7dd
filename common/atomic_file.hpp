// Output files are written atomically (DESIGN.md, Errors): temporary file in
// the same directory, fsync, rename. A failure leaves the old file intact.
#pragma once

#include <string>

namespace stewart {

/// Writes `content` to `path` atomically. Returns an empty string on success,
/// otherwise what went wrong (with the path and the system's reason).
std::string writeFileAtomically(const std::string& path, const std::string& content);

}  // namespace stewart
