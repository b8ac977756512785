# base: what every stage needs and none owns: typed user errors, checks, atomic file output, file stamps.
add_library(vicinity_base STATIC AtomicFile.cpp FileStamp.cpp)
target_include_directories(vicinity_base PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vicinity_base PUBLIC vicinity_flags)

if(VICINITY_TESTS)
  vicinity_add_test(base_tests SOURCES AtomicFile_test.cpp InputError_test.cpp LIBS vicinity_base)
endif()
