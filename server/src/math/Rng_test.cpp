#include "math/Rng.h"

#include <gtest/gtest.h>

namespace vicinity {
namespace {

TEST(Rng, MatchesPcg32ReferenceSequence) {
  // First outputs of the PCG32 reference demo (pcg32-demo, seed 42, stream 54).
  Rng rng(42u, 54u);
  const std::uint32_t expected[] = {0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e};
  for (std::uint32_t e : expected) EXPECT_EQ(rng.next_u32(), e);
}

TEST(Rng, StreamsAreIndependentAndUniformIsInUnitInterval) {
  Rng a(7, 1), b(7, 2);
  int equal = 0;
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    const float u = a.uniform_float();
    ASSERT_GE(u, 0.f);
    ASSERT_LT(u, 1.f);
    sum += u;
    equal += a.next_u32() == b.next_u32();
  }
  EXPECT_LT(equal, 3);
  EXPECT_NEAR(sum / 10000, 0.5, 0.01);
}

TEST(Rng, AdvanceSkipsExactlyThatManyNumbers) {
  for (const std::uint64_t delta : {0ull, 1ull, 2ull, 7ull, 64ull, 1000ull, 12345ull}) {
    Rng stepped(99u, 1234u), jumped(99u, 1234u);
    for (std::uint64_t k = 0; k < delta; ++k) stepped.next_u32();
    jumped.advance(delta);
    EXPECT_EQ(jumped, stepped) << delta;
    EXPECT_EQ(jumped.next_u32(), stepped.next_u32()) << delta;
  }
  // A full period (2^64) comes back to the start.
  Rng a(5u, 6u), b(5u, 6u);
  a.advance(~0ull);
  a.next_u32();
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace vicinity
