// A 256-entry int8 table applied 64 bytes at a time with AVX-512 VBMI (vpermi2b): the
// requantisation of a concat input (optimised_kernels.cpp) and the table_lookup op. Built
// with -mavx512f -mavx512bw -mavx512vbmi for this file only; the dispatcher calls it after
// its check for the VNNI set, which includes VBMI. Bit-exact by construction: every output
// byte is a table entry, chosen by the same index as the scalar apply_table (x + 128).
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "firmware/perception/kernels/simd_kernels.hpp"

namespace parallax::perception::simd::vbmi {

void table_lookup(const std::int8_t* table, const std::int8_t* src, std::size_t n,
                  std::int8_t* dst) {
  // vpermi2b picks one of 128 bytes by an index's low seven bits: two lookups cover the
  // table's halves, and the index's top bit picks between them.
  const __m512i t0 = _mm512_loadu_si512(table);
  const __m512i t1 = _mm512_loadu_si512(table + 64);
  const __m512i t2 = _mm512_loadu_si512(table + 128);
  const __m512i t3 = _mm512_loadu_si512(table + 192);
  const __m512i flip = _mm512_set1_epi8(static_cast<char>(0x80));
  for (std::size_t i = 0; i < n; i += 64) {
    const std::size_t left = n - i;
    const __mmask64 m = left >= 64 ? ~__mmask64{0} : (__mmask64{1} << left) - 1U;
    const __m512i index = _mm512_xor_si512(_mm512_maskz_loadu_epi8(m, src + i), flip);
    const __m512i low = _mm512_permutex2var_epi8(t0, index, t1);
    const __m512i high = _mm512_permutex2var_epi8(t2, index, t3);
    _mm512_mask_storeu_epi8(dst + i, m,
                            _mm512_mask_blend_epi8(_mm512_movepi8_mask(index), low, high));
  }
}

}  // namespace parallax::perception::simd::vbmi
