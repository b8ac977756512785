# render: camera, colour maps, shading, the tiled two-pass renderer and its Frame.
add_library(vicinity_render STATIC Camera.cpp CategoricalColors.cpp ColorMap.cpp ColorMapTables.cpp FrameExr.cpp PrimaryRays.cpp Renderer.cpp)
target_link_libraries(vicinity_render PUBLIC vicinity_trace vicinity_edges vicinity_textures TBB::tbb PRIVATE vicinity_imageio)

if(VICINITY_TESTS)
  vicinity_add_test(render_tests
    SOURCES CategoricalColors_test.cpp ColorMap_test.cpp Camera_test.cpp Renderer_test.cpp RendererRobustness_test.cpp RendererTextures_test.cpp
    LIBS vicinity_render vicinity_bake)
endif()
