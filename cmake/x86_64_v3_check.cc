// Exits 0 when the machine running it has x86-64-v3 (AVX2, BMI2, ...):
// CMakeLists.txt runs it to decide HAIRSIM_X86_64_V3=AUTO.
int main() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("x86-64-v3") ? 0 : 1;
}
