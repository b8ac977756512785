# trace: the Embree device, per-crop sphere BVHs, and robust ray/sphere intersection.
find_package(embree 3.13 REQUIRED)
add_library(vicinity_trace STATIC EmbreeDevice.cpp SphereBvh.cpp)
target_link_libraries(vicinity_trace PUBLIC vicinity_scene embree)

if(VICINITY_TESTS)
  vicinity_add_test(trace_tests SOURCES SphereIntersect_test.cpp SphereBvh_test.cpp LIBS vicinity_trace)
endif()
