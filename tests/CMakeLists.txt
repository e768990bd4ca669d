# Each test binary mirrors one concept; CTest labels: unit, gl, service, slow.
include(GoogleTest)

function(hairsim_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main hairsim_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

# The core, one binary per concept; the stage tests reach into sim/src.
foreach(t forces model skeleton region substances state geometry thread_pool brush hair_volume trig
    hair_file groom_import head_mesh capture_import)
  hairsim_test(${t}_test LABEL unit LIBS hairsim::sim_internals SOURCES ${t}_test.cc)
endforeach()
foreach(t dynamics collision figure5 determinism)
  hairsim_test(${t}_test LABEL slow LIBS hairsim::sim_internals SOURCES ${t}_test.cc)
endforeach()
hairsim_test(body_mesh_test LABEL unit LIBS hairsim_image SOURCES body_mesh_test.cc)
hairsim_test(encode_test LABEL unit LIBS hairsim_image SOURCES encode_test.cc)
hairsim_test(srgb_test LABEL unit LIBS hairsim::renderer_internals SOURCES srgb_test.cc)
hairsim_test(downsample_test LABEL unit LIBS hairsim::renderer SOURCES downsample_test.cc)
hairsim_test(camera_test LABEL unit LIBS hairsim::renderer_internals SOURCES camera_test.cc)
hairsim_test(strand_lanes_test LABEL unit LIBS hairsim::renderer_internals SOURCES strand_lanes_test.cc)
hairsim_test(hair_shading_test LABEL gl LIBS hairsim::renderer_internals hairsim::sim_internals
  SOURCES hair_shading_test.cc)
hairsim_test(renderer_gl_test LABEL gl LIBS hairsim::renderer SOURCES renderer_gl_test.cc)
target_compile_definitions(renderer_gl_test PRIVATE HAIRSIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
hairsim_test(service_test LABEL service LIBS hairsim_service SOURCES service_test.cc)
hairsim_test(service_bounds_test LABEL service LIBS hairsim_service SOURCES service_bounds_test.cc)
hairsim_test(jobs_test LABEL service LIBS hairsim_service SOURCES jobs_test.cc)
# The service's parts without a server or GL.
foreach(t convert session_manager render_cache memory_budget tenants observer shot_path)
  hairsim_test(${t}_test LABEL unit LIBS hairsim_service SOURCES ${t}_test.cc)
endforeach()
add_test(NAME e2e.hairsimd_hairctl COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl>)
set_tests_properties(e2e.hairsimd_hairctl PROPERTIES LABELS service TIMEOUT 300)
add_test(NAME e2e.capture COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/capture_e2e_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl>)
set_tests_properties(e2e.capture PROPERTIES LABELS service TIMEOUT 300)
add_test(NAME e2e.job_disk COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/job_disk_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl>)
set_tests_properties(e2e.job_disk PROPERTIES LABELS service TIMEOUT 300)
add_test(NAME e2e.batch COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl>)
set_tests_properties(e2e.batch PROPERTIES LABELS service TIMEOUT 300)
add_test(NAME e2e.tls COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tls_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl>)
set_tests_properties(e2e.tls PROPERTIES LABELS service TIMEOUT 300)
add_test(NAME e2e.tenants COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tenants_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl>)
set_tests_properties(e2e.tenants PROPERTIES LABELS service TIMEOUT 300)
add_test(NAME e2e.durability COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/durability_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl>)
set_tests_properties(e2e.durability PROPERTIES LABELS service TIMEOUT 300)
add_test(NAME e2e.observability COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/observability_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl>)
set_tests_properties(e2e.observability PROPERTIES LABELS service TIMEOUT 300)
# Load: 16 clients of mixed calls, 20 s in every run; HAIRSIM_SOAK_SECONDS
# (e.g. 600) adds a long soak under the slow label.
add_executable(hairsim_flood flood.cc)
target_link_libraries(hairsim_flood PRIVATE hairsim_proto hairsim_warnings)
add_test(NAME e2e.call_memory COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/call_memory_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl> $<TARGET_FILE:hairsim_flood>)
set_tests_properties(e2e.call_memory PROPERTIES LABELS service TIMEOUT 300)
add_test(NAME e2e.long_calls COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/long_calls_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl> $<TARGET_FILE:hairsim_flood>)
set_tests_properties(e2e.long_calls PROPERTIES LABELS service TIMEOUT 300)
add_executable(hairsim_load load.cc)
target_link_libraries(hairsim_load PRIVATE hairsim_proto hairsim_warnings)
add_test(NAME e2e.load COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl> $<TARGET_FILE:hairsim_load> 20)
set_tests_properties(e2e.load PROPERTIES LABELS service TIMEOUT 300)
set(HAIRSIM_SOAK_SECONDS 0 CACHE STRING "seconds of the soak test (0: none)")
if(HAIRSIM_SOAK_SECONDS GREATER 0)
  add_test(NAME e2e.soak COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_test.sh
    $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl> $<TARGET_FILE:hairsim_load>
    ${HAIRSIM_SOAK_SECONDS})
  math(EXPR HAIRSIM_SOAK_TIMEOUT "${HAIRSIM_SOAK_SECONDS} + 300")
  set_tests_properties(e2e.soak PROPERTIES LABELS slow TIMEOUT ${HAIRSIM_SOAK_TIMEOUT})
endif()
add_test(NAME deploy.routing_through_nginx COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/routing_test.sh
  $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl> $<TARGET_FILE:hairsim_flood>)
set_tests_properties(deploy.routing_through_nginx PROPERTIES LABELS service TIMEOUT 300)
if(TARGET hairbench)
  add_test(NAME bench.hairbench_json COMMAND /usr/bin/python3
    ${CMAKE_CURRENT_SOURCE_DIR}/hairbench_test.py $<TARGET_FILE:hairbench>)
  set_tests_properties(bench.hairbench_json PROPERTIES LABELS service TIMEOUT 300)
endif()
add_test(NAME deploy.manifests COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/manifests_test.py
  ${PROJECT_SOURCE_DIR} $<TARGET_FILE:hairsimd> $<TARGET_FILE:hairctl> ${HAIRSIM_GATEWAY})
set_tests_properties(deploy.manifests PROPERTIES LABELS service TIMEOUT 300)
if(HAIRSIM_WEB)
  add_test(NAME web.salon COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/web_test.sh
    $<TARGET_FILE:hairsimd> ${HAIRSIM_GATEWAY} ${CMAKE_BINARY_DIR}/web-test)
  set_tests_properties(web.salon PROPERTIES LABELS web TIMEOUT 300)
endif()
