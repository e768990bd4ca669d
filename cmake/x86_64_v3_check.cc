// Exits 0 when the machine running it has x86-64-v3 (AVX2, BMI2, ...):
// CMakeLists.txt runs it to decide HAIRSIM_X86_64_V3=AUTO, with the same
// test the programs make at start (cpu_check.h).
#include "../sim/include/hairsim/sim/cpu_check.h"

int main() {
  return hairsim::CpuHasX86_64V3() ? 0 : 1;
}
