# hairsim_renderer: plain scene struct -> EGL + OpenGL 4.5 compute strand
# rasterizer -> RGBA8, PNG, JPEG.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(PNG REQUIRED)
find_library(TURBOJPEG_LIB turbojpeg REQUIRED)
# hairsim_image: the scene struct, its builder from a state, and the PNG and
# JPEG codecs: no GL (clients and GL-free tests link this alone).
add_library(hairsim_image src/encode.cc src/scene.cc src/scene_builder.cc)
target_include_directories(hairsim_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hairsim_image PUBLIC hairsim::sim PRIVATE PNG::PNG ${TURBOJPEG_LIB} hairsim_warnings)

add_library(hairsim_renderer
  src/camera_math.cc
  src/downsample.cc
  src/egl_context.cc
  src/gl_program.cc
  src/gl_renderer.cc
  src/hair_shading.cc
  src/render_pool.cc
  src/srgb.cc
  src/strand_lighting.cc
  src/strand_raster.cc
)
add_library(hairsim::renderer ALIAS hairsim_renderer)
target_include_directories(hairsim_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hairsim_renderer
  PUBLIC hairsim::sim hairsim_image
  PRIVATE OpenGL::OpenGL OpenGL::EGL hairsim_warnings)
# The strand passes' per-strand loops (projection, radiance) have selects
# and square roots: without trapping math and errno the compiler may
# vectorise them. Neither option changes a result (no fast-math).
set_source_files_properties(src/strand_raster.cc src/strand_lighting.cc src/hair_shading.cc
  PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno")
# hairsim::renderer_internals: the backend's own headers (renderer/src/*.h,
# included as "renderer/src/hair_shading.h"), for the tests that hold its
# two strand paths to the same numbers. Nothing else links it.
add_library(hairsim_renderer_internals INTERFACE)
add_library(hairsim::renderer_internals ALIAS hairsim_renderer_internals)
target_include_directories(hairsim_renderer_internals INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(hairsim_renderer_internals INTERFACE hairsim_renderer OpenGL::OpenGL
  OpenGL::EGL)
