# bake: vicinity shading: per-particle ambient-occlusion textures (sampling, inside texels,
# dilation), streamed to a sink in particle order.
add_library(vicinity_bake STATIC BakeSettings.cpp Baker.cpp Dilation.cpp)
target_link_libraries(vicinity_bake PUBLIC vicinity_trace vicinity_textures TBB::tbb)

if(VICINITY_TESTS)
  vicinity_add_test(bake_tests SOURCES Sampling_test.cpp Dilation_test.cpp Baker_test.cpp LIBS vicinity_bake)
endif()
