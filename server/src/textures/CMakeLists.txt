# textures: the uv mapping and bilinear lookup, TextureSet (8-bit texels for rendering), LiveTextures
# (a live bake's textures while it runs), the baked-texture OpenEXR file (its fast ZIP chunk reader
# through OpenEXR's Core API and libdeflate) and the cache of its 8-bit set.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
add_library(vicinity_textures STATIC TextureFileSchema.cpp TextureFileStreams.cpp TextureFileWriter.cpp TextureFileReader.cpp ZipChunkReader.cpp UvMapping.cpp TextureSet.cpp TextureSetBuilder.cpp TextureCodebook.cpp TextureCache.cpp LiveTextures.cpp LoadTextures.cpp)
target_link_libraries(vicinity_textures PUBLIC vicinity_scene PRIVATE OpenEXR::OpenEXR OpenEXR::OpenEXRCore TBB::tbb PkgConfig::ZSTD PkgConfig::DEFLATE)
if(VICINITY_TESTS)
  vicinity_add_test(textures_tests SOURCES TextureFile_test.cpp TextureCache_test.cpp UvMapping_test.cpp TextureSet_test.cpp LiveTextures_test.cpp ZipChunkReader_test.cpp TextureCodebook_test.cpp LIBS vicinity_textures)
  target_link_libraries(textures_tests PRIVATE OpenEXR::OpenEXR OpenEXR::OpenEXRCore)
endif()
