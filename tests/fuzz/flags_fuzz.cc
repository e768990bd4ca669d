// libFuzzer: hairsimd's command line (ParseFlags) on any arguments (the
// bytes split at NULs, at most 64): an exit code with a message, or flags;
// never a crash.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "flags.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args{"hairsimd"};
  std::string cur;
  for (size_t i = 0; i < size && args.size() < 64; ++i) {
    if (data[i] == 0) {
      args.push_back(cur);
      cur.clear();
    } else {
      cur += static_cast<char>(data[i]);
    }
  }
  if (!cur.empty()) args.push_back(cur);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  hairsim::Flags f;
  (void)hairsim::ParseFlags(static_cast<int>(argv.size()), argv.data(), &f, out, err);
  return 0;
}
