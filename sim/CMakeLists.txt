# hairsim_sim: the physics core. No gRPC and no GL.
add_library(hairsim_sim
  src/body.cc
  src/body_collision.cc
  src/brush.cc
  src/child_strands.cc
  src/environment.cc
  src/forces.cc
  src/geometry.cc
  src/groom.cc
  src/groom_import.cc
  src/hair_collision.cc
  src/file_frame.cc
  src/hair_file.cc
  src/ply_strands.cc
  src/ply.cc
  src/head_mesh.cc
  src/hair_grid.cc
  src/hair_volume.cc
  src/material.cc
  src/model.cc
  src/region.cc
  src/scenes.cc
  src/skeleton.cc
  src/solve.cc
  src/snapshot.cc
  src/state.cc
  src/step.cc
  src/strand_export.cc
  src/substances.cc
  src/thread_pool.cc
  src/workspace.cc
)
add_library(hairsim::sim ALIAS hairsim_sim)
target_include_directories(hairsim_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hairsim_sim PUBLIC Eigen3::Eigen Threads::Threads PRIVATE hairsim_warnings)
# hairsim::sim_internals: the core's own headers (sim/src/*.h, included as
# "sim/src/collision.h"), for the tests and benchmarks that exercise a stage
# on its own. Nothing else links it.
add_library(hairsim_sim_internals INTERFACE)
add_library(hairsim::sim_internals ALIAS hairsim_sim_internals)
target_include_directories(hairsim_sim_internals INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(hairsim_sim_internals INTERFACE hairsim_sim)
# The grid's pair tests and the body's clearance bounds are vector loops with
# selects and square roots: without trapping math and errno the compiler may
# vectorise them. Neither option changes a result (IEEE operations are the
# same; no fast-math).
set_source_files_properties(src/hair_grid.cc src/body.cc PROPERTIES COMPILE_OPTIONS
                            "-fno-trapping-math;-fno-math-errno")
