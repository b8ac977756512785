# jobs: the persistent bake job queue (SQLite) and its runner on a low-priority TBB arena.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)

add_library(vicinity_jobs STATIC JobParams.cpp JobRunner.cpp JobStore.cpp LauncherBake.cpp Sqlite.cpp)
target_link_libraries(vicinity_jobs PUBLIC vicinity_bake vicinity_textures PkgConfig::SQLITE3 TBB::tbb)

if(VICINITY_TESTS)
  vicinity_add_test(jobs_tests SOURCES JobParams_test.cpp JobStore_test.cpp JobRunner_test.cpp LauncherBake_test.cpp LIBS vicinity_jobs)
endif()
