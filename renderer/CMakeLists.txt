# hairsim_renderer: plain scene struct -> EGL + OpenGL 4.5 compute strand
# rasterizer -> RGBA8, PNG, JPEG.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(PNG REQUIRED)
find_library(TURBOJPEG_LIB turbojpeg REQUIRED)
add_library(hairsim_renderer
  src/egl_context.cc
  src/encode.cc
  src/gl_renderer.cc
  src/render_pool.cc
  src/scene.cc
  src/scene_builder.cc
)
add_library(hairsim::renderer ALIAS hairsim_renderer)
target_include_directories(hairsim_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hairsim_renderer
  PUBLIC hairsim::sim
  PRIVATE OpenGL::OpenGL OpenGL::EGL PNG::PNG ${TURBOJPEG_LIB} hairsim_warnings)
