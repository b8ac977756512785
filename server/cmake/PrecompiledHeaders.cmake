# Precompiled headers: the standard library, oneTBB and Embree headers most translation units
# include, and GoogleTest for the tests, parsed once per build instead of once per file. Parsing
# is 50-70% of a file's compile time here (GCC's -ftime-report), most of it in these headers
# (GoogleTest 1.4 s, oneTBB 1.5 s on this VM); docs/BENCHMARKS.md, "make test time".
#
# Two donors build the headers, one with the libraries' flags and one with the tests' (-O2 in
# Release); every library and test reuses its donor's (REUSE_FROM), so the headers are compiled
# twice per build, not once per target. A target with flags of its own (vicinity_bake's
# floating-point options) builds its own copy: GCC refuses a header compiled with other code
# generation options, and -Winvalid-pch makes such a mismatch a build error rather than a silent
# fallback to parsing the text.
#
# On by default in the sanitizer builds only. GCC 12 loses the system-header status of a
# precompiled header's code for the warnings its optimiser raises in inlined library code, and at
# -O2/-O3 those are false positives in std::string and std::vector (-Warray-bounds,
# -Wstringop-overflow) that the same headers parsed from /usr/include do not raise. The ASan
# build compiles at -O1, where GCC does not raise them. The ThreadSanitizer build is -O1 too, but
# its instrumentation brings the -Warray-bounds one back (std::string's move, inlined into
# scene/Fields.h), so with precompiled headers it leaves those two warnings out: the release
# build, which parses every file's includes itself (so it also checks that each file includes
# what it uses), raises them on the same code, and the TSan build is there for races.
if(VICINITY_SANITIZE)
  set(vicinity_pch_default ON)
else()
  set(vicinity_pch_default OFF)
endif()
option(VICINITY_PCH "Precompile the common third-party and standard headers" ${vicinity_pch_default})
if(VICINITY_PCH AND VICINITY_SANITIZE MATCHES "thread")
  target_compile_options(vicinity_flags INTERFACE -Wno-array-bounds -Wno-stringop-overflow)
endif()

set(VICINITY_PCH_HEADERS ${CMAKE_CURRENT_LIST_DIR}/PrecompiledHeaders.h)
set(VICINITY_PCH_TEST_HEADERS ${CMAKE_CURRENT_LIST_DIR}/PrecompiledTestHeaders.h)

# vicinity_pch_donors(): the two donor targets, before any module.
function(vicinity_pch_donors)
  if(NOT VICINITY_PCH)
    return()
  endif()
  file(WRITE ${CMAKE_BINARY_DIR}/pch_donor.cpp "// The donor of the precompiled headers (cmake/PrecompiledHeaders.cmake).\n")
  add_library(vicinity_pch_library OBJECT ${CMAKE_BINARY_DIR}/pch_donor.cpp)
  target_link_libraries(vicinity_pch_library PRIVATE vicinity_flags TBB::tbb embree)
  target_compile_options(vicinity_pch_library PRIVATE -Winvalid-pch)
  target_precompile_headers(vicinity_pch_library PRIVATE ${VICINITY_PCH_HEADERS})
  if(VICINITY_TESTS)
    add_library(vicinity_pch_test OBJECT ${CMAKE_BINARY_DIR}/pch_donor.cpp)
    target_link_libraries(vicinity_pch_test PRIVATE vicinity_flags TBB::tbb embree GTest::gtest)
    target_compile_options(vicinity_pch_test PRIVATE -Winvalid-pch $<$<CONFIG:Release>:-O2>)
    target_precompile_headers(vicinity_pch_test PRIVATE ${VICINITY_PCH_TEST_HEADERS})
  endif()
endfunction()

# vicinity_use_pch(TARGET LIBRARY|TEST|OWN): reuse a donor's headers, or (OWN) compile them for
# this target alone.
function(vicinity_use_pch target kind)
  if(NOT VICINITY_PCH)
    return()
  endif()
  target_compile_options(${target} PRIVATE -Winvalid-pch)
  if(kind STREQUAL "LIBRARY")
    target_precompile_headers(${target} REUSE_FROM vicinity_pch_library)
  elseif(kind STREQUAL "TEST")
    target_precompile_headers(${target} REUSE_FROM vicinity_pch_test)
  else()
    target_precompile_headers(${target} PRIVATE ${VICINITY_PCH_HEADERS})
  endif()
endfunction()
