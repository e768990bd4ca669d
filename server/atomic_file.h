// Files the server keeps (sessions, batch jobs and their frames) are
// written crash-safely: after a crash a file is the old one or the new
// one, never a torn mix.
#pragma once

#include <string>

#include "hairsim/sim/status.h"

namespace hairsim {

// Writes `bytes` to `path` in `dir`: a temporary file, fsync, rename over
// the old one, fsync of the directory. Messages start with `what` (the
// flag or resource the file belongs to).
Status WriteAtomically(const std::string& dir, const std::string& path, const std::string& bytes,
                       const std::string& what = "state-dir");

// The whole of `path`; false when it cannot be read.
bool ReadWholeFile(const std::string& path, std::string* out);

}  // namespace hairsim
