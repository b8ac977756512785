// ZipBytes: the byte transforms OpenEXR's ZIP and ZIPS compressors wrap around deflate, undone
// (the OpenEXR file layout: before deflating, the bytes of a chunk are split into its even-indexed
// then its odd-indexed bytes, and each byte but the first is replaced by its difference from the
// one before plus 128). Header-only so that the tests check them against the plain loops; SSE2
// where the target has it, because they touch every byte of a file (half a gigabyte for 10^6
// textures) on the load's critical path. Internal to the textures module.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vicinity::texture_file::zip_bytes {

// In place: t[i] = t[i - 1] + t[i] - 128 (mod 256), from the front.
inline void undo_predictor(std::uint8_t* t, std::size_t n) {
  if (n < 2) return;
  std::size_t i = 1;
#if defined(__SSE2__)
  // Sixteen bytes at a time: their differences summed by a prefix sum in log steps, then offset by
  // the last byte before them.
  const __m128i bias = _mm_set1_epi8(static_cast<char>(0x80));
  __m128i carry = _mm_set1_epi8(static_cast<char>(t[0]));
  for (; i + 16 <= n; i += 16) {
    __m128i d = _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(t + i)), bias);
    d = _mm_add_epi8(d, _mm_slli_si128(d, 1));
    d = _mm_add_epi8(d, _mm_slli_si128(d, 2));
    d = _mm_add_epi8(d, _mm_slli_si128(d, 4));
    d = _mm_add_epi8(d, _mm_slli_si128(d, 8));
    const __m128i r = _mm_add_epi8(d, carry);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(t + i), r);
    // Byte 15 of r into every byte.
    __m128i last = _mm_srli_si128(r, 15);
    last = _mm_unpacklo_epi8(last, last);
    last = _mm_unpacklo_epi16(last, last);
    carry = _mm_shuffle_epi32(last, 0);
  }
#endif
  for (; i < n; ++i) t[i] = static_cast<std::uint8_t>(t[i - 1] + t[i] - 128);
}

// out[2k] = t[k], out[2k + 1] = t[(n + 1) / 2 + k]: the two halves of `t` woven back together.
inline void interleave(const std::uint8_t* t, std::size_t n, std::uint8_t* out) {
  const std::uint8_t* even = t;
  const std::uint8_t* odd = t + (n + 1) / 2;
  std::size_t k = 0;
  const std::size_t pairs = n / 2;
#if defined(__SSE2__)
  for (; k + 16 <= pairs; k += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(even + k));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(odd + k));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k), _mm_unpacklo_epi8(a, b));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k + 16), _mm_unpackhi_epi8(a, b));
  }
#endif
  for (; k < pairs; ++k) {
    out[2 * k] = even[k];
    out[2 * k + 1] = odd[k];
  }
  if (n % 2 == 1) out[n - 1] = even[pairs];
}

}  // namespace vicinity::texture_file::zip_bytes
