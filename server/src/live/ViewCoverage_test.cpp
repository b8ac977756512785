#include "live/ViewCoverage.h"

#include <gtest/gtest.h>

#include "render/Frame.h"

namespace vicinity {
namespace {

Frame frame_of(std::vector<std::uint32_t> primitives, std::uint64_t live_samples = 0, std::uint64_t exact = 0) {
  Frame f;
  f.primitives = std::move(primitives);
  f.live_samples = live_samples;
  f.live_exact_samples = exact;
  return f;
}

TEST(ViewCoverage, CountsPixelsPerPrimitiveTheirLevelsAndTheFinalSamples) {
  LiveTextures textures(4, 2, 1, 1.f, 1.f);
  textures.publish_full(1, std::vector<float>(4, 0.5f));
  textures.publish_estimate(2, std::vector<float>(1, 0.5f));
  ViewCoverage c;
  // Converged: the renderer's count of samples that read final texels only.
  c.measure(frame_of({kNoParticle, 1, 1, 2, 3, 3, 3, kNoParticle, 1}, 28, 12), 4, &textures);
  EXPECT_EQ(c.particle_pixels(), 7u);
  EXPECT_DOUBLE_EQ(c.converged(), 12.0 / 28);
  EXPECT_DOUBLE_EQ(c.estimated(), 4.0 / 7);  // particle 1's three pixels and particle 2's one
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> expected{{1, 3}, {2, 1}, {3, 3}};
  EXPECT_EQ(c.visible(), expected);
  // The next frame starts from zero; one rendered before the bake existed converged nothing.
  c.measure(frame_of({3}), 4, nullptr);
  EXPECT_EQ(c.visible(), (std::vector<std::pair<std::uint32_t, std::uint32_t>>{{3, 1}}));
  EXPECT_DOUBLE_EQ(c.converged(), 0.0);
  EXPECT_DOUBLE_EQ(c.estimated(), 0.0);
  c.measure(frame_of({3}, 4, 4), 4, &textures);
  EXPECT_DOUBLE_EQ(c.converged(), 1.0);
  // Nothing but background: nothing is waiting.
  c.measure(frame_of({kNoParticle}), 4, &textures);
  EXPECT_TRUE(c.visible().empty());
  EXPECT_DOUBLE_EQ(c.converged(), 1.0);
}

}  // namespace
}  // namespace vicinity
