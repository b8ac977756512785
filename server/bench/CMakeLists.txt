# Benchmarks (`make bench`), never run as tests: they report figures for docs/BENCHMARKS.md.
# Not in `all` (added with EXCLUDE_FROM_ALL): `make build`, and so `make test`, which runs none of
# them, skips them; `make bench` builds the `benchmarks` target, every executable added here.
add_executable(bench_load bench_load.cpp)
target_link_libraries(bench_load PRIVATE vicinity_scene vicinity_flags)
set_target_properties(bench_load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_series bench_series.cpp)
target_link_libraries(bench_series PRIVATE vicinity_scene vicinity_flags)
set_target_properties(bench_series PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE vicinity_render vicinity_flags)
set_target_properties(bench_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_bake bench_bake.cpp)
target_link_libraries(bench_bake PRIVATE vicinity_bake vicinity_flags)
set_target_properties(bench_bake PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# PNG (libpng in memory) is bench_codec's reference for lossless frames.
find_package(PNG REQUIRED)
add_executable(bench_codec bench_codec.cpp)
target_link_libraries(bench_codec PRIVATE vicinity_codec vicinity_render PNG::PNG vicinity_flags)
set_target_properties(bench_codec PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_step_reuse bench_step_reuse.cpp)
target_link_libraries(bench_step_reuse PRIVATE vicinity_live vicinity_flags)
set_target_properties(bench_step_reuse PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_reuse bench_reuse.cpp)
target_link_libraries(bench_reuse PRIVATE vicinity_bake vicinity_flags)
set_target_properties(bench_reuse PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_stand_ins bench_stand_ins.cpp)
target_link_libraries(bench_stand_ins PRIVATE vicinity_live vicinity_render vicinity_flags)
set_target_properties(bench_stand_ins PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_live_engine bench_live_engine.cpp)
target_link_libraries(bench_live_engine PRIVATE vicinity_live vicinity_render vicinity_flags)
set_target_properties(bench_live_engine PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_textures bench_textures.cpp)
target_link_libraries(bench_textures PRIVATE vicinity_textures OpenEXR::OpenEXR vicinity_flags)
set_target_properties(bench_textures PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(bench_texture_levels bench_texture_levels.cpp)
target_link_libraries(bench_texture_levels PRIVATE vicinity_render vicinity_textures vicinity_flags)
set_target_properties(bench_texture_levels PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

get_property(bench_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
add_custom_target(benchmarks)
add_dependencies(benchmarks ${bench_targets})
