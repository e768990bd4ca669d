// Whether this CPU can run the instructions the build compiled for. With
// HAIRSIM_X86_64_V3 (CMakeLists.txt) the code uses AVX2; started on a CPU
// without it, the first such instruction would end the process with
// SIGILL and no word of why. The programs call this first and say so.
#pragma once

#include <cstdio>

namespace hairsim {

// What the programs' main() calls first: false (after saying why on
// stderr) when the CPU cannot run this build.
inline bool CpuRunsThisBuild() {
#if defined(__AVX2__) && (defined(__x86_64__) || defined(__i386__))
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("x86-64-v3")) {
    std::fprintf(stderr,
                 "this build of hairsim needs an x86-64-v3 CPU (AVX2); rebuild it with "
                 "-DHAIRSIM_X86_64_V3=OFF\n");
    return false;
  }
#endif
  return true;
}

}  // namespace hairsim
