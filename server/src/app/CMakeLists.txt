# app: the `vicinity` command line (gen, info, render, bake; serve when the server lands).
add_executable(vicinity main.cpp Args.cpp LoadArgs.cpp GenCommand.cpp InfoCommand.cpp RenderCommand.cpp BakeCommand.cpp CropArgs.cpp LoadTextures.cpp)
target_link_libraries(vicinity PRIVATE vicinity_scene vicinity_render vicinity_bake vicinity_imageio vicinity_flags)
set_target_properties(vicinity PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
