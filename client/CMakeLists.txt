# hairsim_figure5: in-process figure-5 demo on the core (until hairctl exists).
add_executable(hairsim_figure5 figure5_local.cc)
target_link_libraries(hairsim_figure5 PRIVATE hairsim::sim hairsim::renderer hairsim_warnings)
