# hairctl: the command-line client of hairsimd; hairctl_spec: the parts of
# its command line a fuzz target runs on their own (the --region spec).
add_library(hairctl_spec region_spec.cc)
target_include_directories(hairctl_spec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hairctl_spec PUBLIC hairsim_proto PRIVATE hairsim_warnings)
find_package(yaml-cpp REQUIRED)
add_library(hairctl_job_spec job_spec.cc)
target_include_directories(hairctl_job_spec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hairctl_job_spec PUBLIC hairsim_proto PRIVATE yaml-cpp hairsim_warnings)
add_executable(hairctl hairctl.cc)
target_link_libraries(hairctl PRIVATE hairctl_spec hairctl_job_spec hairsim_proto
  hairsim_health_proto hairsim_image hairsim_warnings)
if(NOT HAIRSIM_FUZZ)
  add_subdirectory(web)
  set(HAIRSIM_GATEWAY ${HAIRSIM_GATEWAY} PARENT_SCOPE)
  set(HAIRSIM_WEB_OUT ${HAIRSIM_WEB_OUT} PARENT_SCOPE)
endif()
