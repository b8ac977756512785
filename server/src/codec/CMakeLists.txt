# codec: what a frame becomes on the wire: PNG-style row filters + zstd (lossless RGB and the
# edge overlay) and JPEG (lossy, for slow links). docs/CODEC.md is the wire format. The C
# libraries stay PRIVATE: the headers forward-declare the handles they own.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

add_library(vicinity_codec STATIC RowFilter.cpp ZstdCodec.cpp JpegCodec.cpp)
target_link_libraries(vicinity_codec PUBLIC vicinity_base PRIVATE PkgConfig::ZSTD PkgConfig::TURBOJPEG)

if(VICINITY_TESTS)
  vicinity_add_test(codec_tests SOURCES RowFilter_test.cpp ZstdCodec_test.cpp JpegCodec_test.cpp LIBS vicinity_codec)
  # The tests hand-craft zstd frames (raw blocks, skippable frames) with libzstd itself.
  target_link_libraries(codec_tests PRIVATE PkgConfig::ZSTD)
endif()
