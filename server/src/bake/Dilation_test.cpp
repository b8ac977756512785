#include "bake/Dilation.h"

#include <gtest/gtest.h>

namespace vicinity {
namespace {

TEST(Dilation, InsideTexelsTakeTheirOutsideNeighboursAverage) {
  // 4x4: column i = 0 is inside; its neighbours are columns 3 (wrapping) and 1.
  std::vector<float> ao(16);
  std::vector<std::uint8_t> inside(16, 0);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      ao[static_cast<std::size_t>(j * 4 + i)] = i == 1 ? 0.2f : (i == 3 ? 0.6f : 0.f);
      if (i == 0) inside[static_cast<std::size_t>(j * 4)] = 1;
    }
  DilationScratch scratch;
  dilate_inside(4, ao, inside, scratch);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(ao[static_cast<std::size_t>(j * 4)], 0.4f, 1e-6f) << j;
  EXPECT_EQ(ao[1], 0.2f);  // outside texels are untouched
}

TEST(Dilation, FillsRingByRingAndClampsInLatitude) {
  // Rows 0..2 inside, row 3 outside at 0.5: everything becomes 0.5 after three rings.
  std::vector<float> ao(16, 0.f);
  std::vector<std::uint8_t> inside(16, 1);
  for (int i = 0; i < 4; ++i) {
    ao[static_cast<std::size_t>(12 + i)] = 0.5f;
    inside[static_cast<std::size_t>(12 + i)] = 0;
  }
  DilationScratch scratch;
  dilate_inside(4, ao, inside, scratch);
  for (float v : ao) EXPECT_NEAR(v, 0.5f, 1e-6f);
}

TEST(Dilation, BuriedParticleBecomesDark) {
  std::vector<float> ao(16, 0.7f);
  std::vector<std::uint8_t> inside(16, 1);
  DilationScratch scratch;
  dilate_inside(4, ao, inside, scratch);
  for (float v : ao) EXPECT_EQ(v, 0.f);
}

}  // namespace
}  // namespace vicinity
