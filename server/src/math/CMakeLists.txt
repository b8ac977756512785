# math: small value types (Vec3, Bounds3), the deterministic random number generator, and
# call-free trigonometry for vectorised loops.
add_library(vicinity_math INTERFACE)
target_include_directories(vicinity_math INTERFACE ${PROJECT_SOURCE_DIR}/src)

if(VICINITY_TESTS)
  vicinity_add_test(math_tests SOURCES Vec3_test.cpp Rng_test.cpp FastTrig_test.cpp LIBS vicinity_math)
endif()
