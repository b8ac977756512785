#include "live/ViewCoverage.h"

#include <gtest/gtest.h>

#include "render/Frame.h"

namespace vicinity {
namespace {

TEST(ViewCoverage, CountsPixelsPerPrimitiveAndTheirLevels) {
  LiveTextures textures(4, 2, 1, 1.f, 1.f);
  textures.publish_full(1, std::vector<float>(4, 0.5f));
  textures.publish_estimate(2, std::vector<float>(1, 0.5f));
  const std::vector<std::uint32_t> pixels{kNoParticle, 1, 1, 2, 3, 3, 3, kNoParticle, 1};
  ViewCoverage c;
  c.measure(pixels, 4, &textures);
  EXPECT_EQ(c.particle_pixels(), 7u);
  EXPECT_DOUBLE_EQ(c.converged(), 3.0 / 7);  // particle 1's three pixels
  EXPECT_DOUBLE_EQ(c.estimated(), 4.0 / 7);  // and particle 2's one
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> expected{{1, 3}, {2, 1}, {3, 3}};
  EXPECT_EQ(c.visible(), expected);
  // The next frame starts from zero.
  c.measure(std::vector<std::uint32_t>{3}, 4, nullptr);
  EXPECT_EQ(c.visible(), (std::vector<std::pair<std::uint32_t, std::uint32_t>>{{3, 1}}));
  EXPECT_DOUBLE_EQ(c.converged(), 0.0);
  // Nothing but background: nothing is waiting.
  c.measure(std::vector<std::uint32_t>{kNoParticle}, 4, &textures);
  EXPECT_TRUE(c.visible().empty());
  EXPECT_DOUBLE_EQ(c.converged(), 1.0);
}

}  // namespace
}  // namespace vicinity
