# libFuzzer targets (HAIRSIM_FUZZ=ON, clang): each runs its seed corpus and
# then fuzzes for HAIRSIM_FUZZ_SECONDS under `ctest -L fuzz`, in a copy of
# the corpus (the repository's stays as committed). A crash it finds goes
# into corpus/TARGET/ as a regression input once fixed.
set(HAIRSIM_FUZZ_SECONDS 20 CACHE STRING "seconds each fuzz target runs in ctest -L fuzz")
function(hairsim_fuzz name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${F_LIBS} hairsim_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz.${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh $<TARGET_FILE:${name}>
    ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${HAIRSIM_FUZZ_SECONDS})
  math(EXPR timeout "${HAIRSIM_FUZZ_SECONDS} + 120")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
endfunction()
hairsim_fuzz(snapshot_fuzz LIBS hairsim::sim)
hairsim_fuzz(requests_fuzz LIBS hairsim_service)
hairsim_fuzz(tenants_fuzz LIBS hairsim_service)
hairsim_fuzz(flags_fuzz LIBS hairsim_service)
hairsim_fuzz(region_fuzz LIBS hairctl_spec)
# One target for the three hair-file formats: the first byte picks the format.
hairsim_fuzz(hair_file_fuzz LIBS hairsim::sim)
# OBJ and PLY head meshes: the first byte picks the format.
hairsim_fuzz(head_mesh_fuzz LIBS hairsim::sim)
add_custom_target(fuzz_targets DEPENDS snapshot_fuzz requests_fuzz tenants_fuzz flags_fuzz
  region_fuzz hair_file_fuzz head_mesh_fuzz)
