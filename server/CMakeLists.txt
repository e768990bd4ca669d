# hairsim_service: the gRPC service over the core; hairsimd: the server binary.
add_library(hairsim_service atomic_file.cc convert.cc flags.cc memory_budget.cc render_cache.cc service.cc
  observer.cc session_manager.cc session_store.cc
  service_jobs.cc job_table.cc shot_path.cc tenants.cc tls.cc token_gate.cc idle_watch.cc)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)
target_include_directories(hairsim_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hairsim_service PUBLIC hairsim_proto hairsim::sim hairsim::renderer
  prometheus-cpp::core PRIVATE OpenSSL::Crypto hairsim_warnings)

add_executable(hairsimd main.cc)
target_link_libraries(hairsimd PRIVATE hairsim_service gRPC::grpc++_reflection prometheus-cpp::pull
  hairsim_warnings)
