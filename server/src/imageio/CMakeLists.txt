# imageio: the renderer's image files: 8-bit sRGB PNG (libpng) and float OpenEXR with named
# channels (OpenEXR 3). Both writers are atomic through base's AtomicFile; the libraries stay
# PRIVATE, so only ImageIO.h (std types only) is seen by the stages that write images.
find_package(PNG REQUIRED)

add_library(vicinity_imageio STATIC Png.cpp Exr.cpp)
target_link_libraries(vicinity_imageio PUBLIC vicinity_base PRIVATE PNG::PNG OpenEXR::OpenEXR)

if(VICINITY_TESTS)
  vicinity_add_test(imageio_tests SOURCES ImageIO_test.cpp LIBS vicinity_imageio)
  # The tests cross-check our files with the libraries' own readers, write odd PNG and EXR variants
  # and check the IHDR CRC with zlib (which FindPNG has already found).
  target_link_libraries(imageio_tests PRIVATE PNG::PNG OpenEXR::OpenEXR ZLIB::ZLIB)
endif()
