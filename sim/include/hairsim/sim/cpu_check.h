// Whether this CPU can run the instructions the build compiled for. With
// HAIRSIM_X86_64_V3 (CMakeLists.txt) the code uses AVX2; started on a CPU
// without it, the first such instruction would end the process with
// SIGILL and no word of why. The programs call this first and say so.
#pragma once

#include <cstdio>

namespace hairsim {

// Whether this CPU has x86-64-v3, by the features of it that GCC and
// clang both name (clang 14 takes neither "x86-64-v3" nor "f16c", "lzcnt"
// or "movbe", which every CPU with AVX2, BMI2 and FMA has). The build's
// AUTO check (cmake/x86_64_v3_check.cc) asks the same, so that a clang
// build is not turned to baseline without a word.
inline bool CpuHasX86_64V3() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx") && __builtin_cpu_supports("avx2") &&
         __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
         __builtin_cpu_supports("fma") && __builtin_cpu_supports("popcnt") &&
         __builtin_cpu_supports("sse4.2");
#else
  return false;
#endif
}

// What the programs' main() calls first: false (after saying why on
// stderr) when the CPU cannot run this build.
inline bool CpuRunsThisBuild() {
#if defined(__AVX2__) && (defined(__x86_64__) || defined(__i386__))
  if (!CpuHasX86_64V3()) {
    std::fprintf(stderr,
                 "this build of hairsim needs an x86-64-v3 CPU (AVX2); rebuild it with "
                 "-DHAIRSIM_X86_64_V3=OFF\n");
    return false;
  }
#endif
  return true;
}

}  // namespace hairsim
