# hairsim_proto: generated messages and gRPC stubs of proto/hairsim/v1.
add_library(hairsim_proto hairsim/v1/hairsim.proto)
target_link_libraries(hairsim_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(hairsim_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR})  # hairsim/status_name.h, json_string.h
protobuf_generate(TARGET hairsim_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET hairsim_proto LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})

# The standard health service's client stubs (hairctl health, tests),
# generated from Debian's grpc-proto.
set(HAIRSIM_GRPC_PROTO /usr/share/grpc-proto)
set(HAIRSIM_HEALTH_OUT ${CMAKE_CURRENT_BINARY_DIR}/grpc/health/v1)
add_custom_command(
  OUTPUT ${HAIRSIM_HEALTH_OUT}/health.pb.cc ${HAIRSIM_HEALTH_OUT}/health.pb.h
         ${HAIRSIM_HEALTH_OUT}/health.grpc.pb.cc ${HAIRSIM_HEALTH_OUT}/health.grpc.pb.h
  COMMAND protobuf::protoc -I ${HAIRSIM_GRPC_PROTO} --cpp_out ${CMAKE_CURRENT_BINARY_DIR}
          --grpc_out ${CMAKE_CURRENT_BINARY_DIR}
          --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
          ${HAIRSIM_GRPC_PROTO}/grpc/health/v1/health.proto
  DEPENDS ${HAIRSIM_GRPC_PROTO}/grpc/health/v1/health.proto
  COMMENT "Generating grpc.health.v1 stubs")
add_library(hairsim_health_proto ${HAIRSIM_HEALTH_OUT}/health.pb.cc ${HAIRSIM_HEALTH_OUT}/health.grpc.pb.cc)
target_link_libraries(hairsim_health_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(hairsim_health_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
