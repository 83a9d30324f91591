// The block-row product of an nsgs sweep, c += Σ_{k ≠ kd} W_k r_{ja[k]} over the blocks k of
// one block row of W's block CSR (FCBlockCSR, column-major 3x3 blocks), skipping the diagonal
// block kd. It is ~80% of a sweep's instructions (callgrind on small-cell shear steps: ~12
// off-diagonal blocks per contact), so there are two implementations of the same sum:
//  - NSGSRowScalar: portable; one add per block on each accumulator's dependency chain (as
//    PETSc's MatMult_SeqBAIJ_3 does: without the parentheses the sweep is latency-bound, 3x
//    slower), accumulators in registers (a c[] whose address escapes is stored every block).
//  - NSGSRowAVX2 (x86-64 with AVX2 and FMA, chosen at run time): a block's three columns as
//    4-wide loads (the third masked, so no load leaves the block) times broadcasts of r_j,
//    one FMA chain per column: ~14 instructions per block instead of ~36.
// They differ by round-off (FMA, and the sum's order: per column over the row, not per block).
#pragma once

#include "solvers/petsc_compat.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define DELASSUS_NSGS_AVX2 1
#endif

namespace delassus {

struct NSGSRowScalar {
  static inline void add(const PetscInt *ja, const PetscScalar *wa, PetscInt k0, PetscInt kd, PetscInt k1,
                         const PetscScalar *r, PetscReal c[3]) {
    PetscReal c0 = c[0], c1 = c[1], c2 = c[2];
    auto block = [&](PetscInt k) {
      const PetscScalar *B = wa + 9 * k, *rb = r + 3 * ja[k];
      const PetscReal r0 = rb[0], r1 = rb[1], r2 = rb[2];
      c0 += (B[0] * r0 + B[3] * r1 + B[6] * r2);
      c1 += (B[1] * r0 + B[4] * r1 + B[7] * r2);
      c2 += (B[2] * r0 + B[5] * r1 + B[8] * r2);
    };
    for (PetscInt k = k0; k < kd; k++) block(k);
    for (PetscInt k = kd + 1; k < k1; k++) block(k);
    c[0] = c0, c[1] = c1, c[2] = c2;
  }
};

#ifdef DELASSUS_NSGS_AVX2
inline bool NSGSHaveAVX2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }

#define DELASSUS_AVX2 __attribute__((target("avx2,fma")))
struct NSGSRowAVX2 {
  DELASSUS_AVX2 static inline void add(const PetscInt *ja, const PetscScalar *wa, PetscInt k0, PetscInt kd,
                                       PetscInt k1, const PetscScalar *r, PetscReal c[3]) {
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd();
    for (PetscInt k = k0; k < kd; k++) block(wa + 9 * k, r + 3 * ja[k], a0, a1, a2);
    for (PetscInt k = kd + 1; k < k1; k++) block(wa + 9 * k, r + 3 * ja[k], a0, a1, a2);
    alignas(32) double s[4];
    _mm256_store_pd(s, _mm256_add_pd(_mm256_add_pd(a0, a1), a2));
    c[0] += s[0], c[1] += s[1], c[2] += s[2];
  }

private:
  DELASSUS_AVX2 __attribute__((always_inline)) static inline void block(const PetscScalar *B, const PetscScalar *rb,
                                                                        __m256d &a0, __m256d &a1, __m256d &a2) {
    const __m256i first3 = _mm256_set_epi64x(0, -1, -1, -1);
    a0 = _mm256_fmadd_pd(_mm256_loadu_pd(B), _mm256_broadcast_sd(rb), a0);         // lane 3: B[3], unused
    a1 = _mm256_fmadd_pd(_mm256_loadu_pd(B + 3), _mm256_broadcast_sd(rb + 1), a1); // lane 3: B[6], unused
    a2 = _mm256_fmadd_pd(_mm256_maskload_pd(B + 6, first3), _mm256_broadcast_sd(rb + 2), a2);
  }
};
#else
inline bool NSGSHaveAVX2() { return false; }
#endif

} // namespace delassus
