# catalog: the scenes a server holds (by id, loaded at start or from the data directory), their
# crop BVH caches and baked textures; the bake runner's SceneRegistry (docs/SERVER.md, "Scenes").
add_library(vicinity_catalog STATIC BvhCache.cpp SceneCatalog.cpp SceneTextures.cpp StepCache.cpp)
target_link_libraries(vicinity_catalog PUBLIC vicinity_jobs vicinity_textures vicinity_trace TBB::tbb)

if(VICINITY_TESTS)
  vicinity_add_test(catalog_tests SOURCES BvhCache_test.cpp SceneCatalog_test.cpp StepCache_test.cpp LIBS vicinity_catalog)
endif()
