# proto: the session protocol (proto/vicinity.proto at the repository root), compiled with
# Debian's protoc into this build directory at build time; generated code is never committed.
# The generated sources are third-party style code, so they build without our -Werror flags and
# their headers are SYSTEM includes for the modules that use them.
find_package(Protobuf REQUIRED)

set(VICINITY_PROTO_DIR ${PROJECT_SOURCE_DIR}/../proto)
set(VICINITY_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/vicinity.pb.cc ${CMAKE_CURRENT_BINARY_DIR}/vicinity.pb.h)
add_custom_command(
  OUTPUT ${VICINITY_PROTO_OUT}
  COMMAND protobuf::protoc --cpp_out=${CMAKE_CURRENT_BINARY_DIR} -I ${VICINITY_PROTO_DIR} ${VICINITY_PROTO_DIR}/vicinity.proto
  DEPENDS ${VICINITY_PROTO_DIR}/vicinity.proto protobuf::protoc
  COMMENT "protoc: vicinity.proto -> C++"
  VERBATIM)
add_library(vicinity_proto STATIC ${VICINITY_PROTO_OUT})
target_include_directories(vicinity_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(vicinity_proto PUBLIC protobuf::libprotobuf)
