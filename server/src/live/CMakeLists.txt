# live: vicinity shading that follows the crop: in-memory, visible-first, progressive bakes of the
# crops sessions look at (LiveBake), shared between sessions and bounded in memory by the server's
# LiveBakeService, which also turns a converged bake into a done job (docs/LIVE_AO.md).
add_library(vicinity_live STATIC LiveBake.cpp LiveBakeService.cpp Reuse.cpp RowSpill.cpp ViewCoverage.cpp)
target_link_libraries(vicinity_live PUBLIC vicinity_bake vicinity_catalog vicinity_jobs vicinity_render vicinity_textures TBB::tbb)

if(VICINITY_TESTS)
  vicinity_add_test(live_tests SOURCES LiveBake_test.cpp LiveBakeService_test.cpp ViewCoverage_test.cpp LIBS vicinity_live vicinity_render)
endif()
