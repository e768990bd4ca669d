# hairctl: the command-line client of hairsimd.
add_executable(hairctl hairctl.cc)
target_link_libraries(hairctl PRIVATE hairsim_proto hairsim_health_proto hairsim_image hairsim_warnings)
