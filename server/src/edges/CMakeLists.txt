# edges: silhouette edges from a depth buffer (Laplacian of positive differences), graded and
# 5x5 variants, and the downsampling of supersampled masks.
add_library(vicinity_edges STATIC Edges.cpp)
target_link_libraries(vicinity_edges PUBLIC vicinity_base)

if(VICINITY_TESTS)
  vicinity_add_test(edges_tests SOURCES Edges_test.cpp LIBS vicinity_edges)
endif()
