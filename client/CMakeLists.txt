# hairsim_figure5: in-process figure-5 demo on the core (until hairctl exists).
add_executable(hairsim_figure5 figure5_local.cc)
target_link_libraries(hairsim_figure5 PRIVATE hairsim::sim hairsim::renderer hairsim_warnings)

# hairctl: the command-line client of hairsimd.
add_executable(hairctl hairctl.cc)
target_link_libraries(hairctl PRIVATE hairsim_proto hairsim_health_proto hairsim_image hairsim_warnings)
