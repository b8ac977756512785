# trace: the Embree device, per-crop sphere BVHs, robust ray/sphere intersection, and the sphere grid
# for exact point-in-sphere queries; the spheres buried in others (left out of renders); the Morton order of a BVH's primitives (work handed out in space).
add_library(vicinity_trace STATIC EmbreeDevice.cpp HiddenSpheres.cpp MortonOrder.cpp SphereBvh.cpp SphereGrid.cpp)
target_link_libraries(vicinity_trace PUBLIC vicinity_scene embree TBB::tbb)

if(VICINITY_TESTS)
  vicinity_add_test(trace_tests SOURCES EmbreeDevice_test.cpp SphereGrid_test.cpp SphereIntersect_test.cpp SphereBvh_test.cpp MortonOrder_test.cpp HiddenSpheres_test.cpp LIBS vicinity_trace)
endif()
