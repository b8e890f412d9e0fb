/* Internal to mm_flow.c (not a public interface): the lane scans of the
 * tiled matching's per-query step. A tile's candidates are a structure of
 * arrays padded to whole MM_FLOW_CHUNK chunks, 16-byte aligned; lane counts
 * passed in are whole chunks. Candidates are (d2, index) keys packed into one
 * uint64_t so that integer order is (d2, index) order. The SSE2 and scalar
 * paths (MM_FLOW_NO_SIMD) compute the same values in the same order: the
 * results are bit-identical. No state, no allocation. */
#ifndef MM_FLOW_SCAN_H
#define MM_FLOW_SCAN_H

#include <math.h>
#include <stdint.h>
#include <string.h>
#include "mm_flow.h"

/* SSE2 is part of x86-64: the candidate scans use it there (movemask
 * compaction, masked minimum); elsewhere, or with MM_FLOW_NO_SIMD, the
 * scalar loops compute the same values in the same order. */
#if defined(__SSE2__) && !defined(MM_FLOW_NO_SIMD)
#define MM_FLOW_SSE2 1
#include <emmintrin.h>
#else
#define MM_FLOW_SSE2 0
#endif
#define MM_FLOW_SIMD 4 /* floats per vector: the padding of the scan lists */
#define MM_FLOW_ALIGN _Alignas(16)

/* A candidate as one sortable integer: the bits of a non-negative float keep
 * its order, so (d2 bits << 32 | index) orders exactly like (d2, index). */
static inline uint64_t mm_flow_scan_key(float d2, int32_t idx)
{
  uint32_t b;
  memcpy(&b, &d2, sizeof b);
  return ((uint64_t)b << 32) | (uint32_t)idx;
}

static inline float mm_flow_scan_key_d2(uint64_t key)
{
  uint32_t b = (uint32_t)(key >> 32);
  float d2;
  memcpy(&d2, &b, sizeof d2);
  return d2;
}

/* (HSV distance, key) lexicographic: eq. 2.1's argmin with its tie rule. */
static inline int mm_flow_scan_less(float ha, uint64_t ka, float hb, uint64_t kb)
{
  return ha < hb || (ha == hb && ka < kb);
}

/* A tile's candidates: coordinates and HSV cone colours, structure of
 * arrays padded to whole chunks (16-byte aligned). */
typedef struct {
  const float *x, *y, *z, *h0, *h1, *h2;
} mm_flow_scan_cand_t;

/* Reorders a[0..n) so that a[0..k) are the k smallest (unsorted), 0 < k < n.
 * Out of line: only for a query whose K-th bin holds more than 16 keys. */
void mm_flow_scan_select(uint64_t *a, int n, int k);

/* The per-query scans below are static inline: called several times per
 * query, out of line (in mm_flow_scan.c) they cost bench-recog's flow ~0.15
 * ms of 18.4 a pair (measured); inlined, they compile as before the split. */

/* Pass 1 over the lanes [0, nend) (whole chunks): each lane's d2 to q (D,
 * mm_kd_d2's expression in its order: bit-identical) and bin (Bn): within
 * u2, min(trunc(d2 * scale), MM_FLOW_BINS - 1), monotonic in d2; beyond,
 * MM_FLOW_BINS. No compaction: every lane is written. Returns the number of
 * lanes within u2. */
static inline int mm_flow_scan_bin(const mm_flow_scan_cand_t *c, int nend, const float q[3], float u2, float scale,
                                   float *D, int32_t *Bn)
{
  const float maxb = (float)(MM_FLOW_BINS - 1);
#if MM_FLOW_SSE2
  const __m128 qx = _mm_set1_ps(q[0]), qy = _mm_set1_ps(q[1]), qz = _mm_set1_ps(q[2]);
  const __m128 vu2 = _mm_set1_ps(u2), vsc = _mm_set1_ps(scale), vmx = _mm_set1_ps(maxb);
  const __m128i vout = _mm_set1_epi32(MM_FLOW_BINS);
  __m128i acc = _mm_setzero_si128();
  for (int j0 = 0; j0 < nend; j0 += 4) {
    const __m128 dx = _mm_sub_ps(_mm_load_ps(c->x + j0), qx);
    const __m128 dy = _mm_sub_ps(_mm_load_ps(c->y + j0), qy);
    const __m128 dz = _mm_sub_ps(_mm_load_ps(c->z + j0), qz);
    const __m128 d = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    const __m128i in = _mm_castps_si128(_mm_cmple_ps(d, vu2));
    const __m128i bi = _mm_cvttps_epi32(_mm_min_ps(_mm_mul_ps(d, vsc), vmx));
    _mm_store_ps(D + j0, d);
    _mm_store_si128((__m128i *)(void *)(Bn + j0), _mm_or_si128(_mm_and_si128(in, bi), _mm_andnot_si128(in, vout)));
    acc = _mm_sub_epi32(acc, in);
  }
  MM_FLOW_ALIGN int32_t v[4];
  _mm_store_si128((__m128i *)(void *)v, acc);
  return v[0] + v[1] + v[2] + v[3];
#else
  int n = 0;
  for (int j = 0; j < nend; j++) {
    const float dx = c->x[j] - q[0], dy = c->y[j] - q[1], dz = c->z[j] - q[2];
    const float d = dx * dx + dy * dy + dz * dz;
    float b = d * scale;
    b = b < maxb ? b : maxb;
    const int in = d <= u2;
    D[j] = d;
    Bn[j] = in ? (int32_t)b : MM_FLOW_BINS;
    n += in;
  }
  return n;
#endif
}

/* The bins of lanes [0, nend) as bytes (B8, padded with 16 bytes of 127:
 * above every bin), for counts 16 lanes at a time. */
static inline void mm_flow_scan_pack(const int32_t *Bn, int nend, uint8_t *B8)
{
#if MM_FLOW_SSE2
  for (int j0 = 0; j0 < nend; j0 += 8) { /* nend: whole chunks of 8 */
    const __m128i lo = _mm_load_si128((const __m128i *)(const void *)(Bn + j0));
    const __m128i hi = _mm_load_si128((const __m128i *)(const void *)(Bn + j0 + 4));
    const __m128i w = _mm_packs_epi32(lo, hi); /* bins are 0..MM_FLOW_BINS: no saturation */
    _mm_storel_epi64((__m128i *)(void *)(B8 + j0), _mm_packus_epi16(w, w));
  }
#else
  for (int j = 0; j < nend; j++)
    B8[j] = (uint8_t)Bn[j];
#endif
  for (int j = nend; j < nend + 16; j++)
    B8[j] = 127;
}

/* The number of lanes [0, nend) of bin <= b (B8 from mm_flow_scan_pack). */
static inline int mm_flow_scan_count_le(const uint8_t *B8, int nend, int b)
{
#if MM_FLOW_SSE2
  const __m128i vb = _mm_set1_epi8((char)(b + 1)), one = _mm_set1_epi8(1), zero = _mm_setzero_si128();
  __m128i acc = zero;
  for (int j0 = 0; j0 < nend; j0 += 16) { /* signed bytes: bins 0..32 and the pad 127 */
    const __m128i x = _mm_loadu_si128((const __m128i *)(const void *)(B8 + j0));
    acc = _mm_add_epi64(acc, _mm_sad_epu8(_mm_and_si128(_mm_cmplt_epi8(x, vb), one), zero));
  }
  return _mm_cvtsi128_si32(acc) + _mm_cvtsi128_si32(_mm_unpackhi_epi64(acc, acc));
#else
  int n = 0;
  for (int j = 0; j < nend; j++)
    n += B8[j] <= b;
  return n;
#endif
}

/* Pass 2 over the lanes [0, n2): among those of bins below bstar, the HSV
 * minimum *bh and, among the lanes at that minimum, the smallest (d2,
 * index) key *bk (INFINITY, UINT64_MAX when there are none): eq. 2.1's
 * argmin with its tie rule. The keys of bin bstar go to ring; returns
 * their count; *nlo counts the lanes below. H receives HSV distances. */
static inline int mm_flow_scan_hsv(const mm_flow_scan_cand_t *c, const float *D, const int32_t *Bn, int n2,
                                   const float hq[3], int bstar, const int32_t *cidx, float *H, uint64_t *ring,
                                   int *nlo, float *bh, uint64_t *bk)
{
  int nr = 0;
  uint64_t best = UINT64_MAX;
#if MM_FLOW_SSE2
  const __m128 h0 = _mm_set1_ps(hq[0]), h1 = _mm_set1_ps(hq[1]), h2 = _mm_set1_ps(hq[2]);
  const __m128i vb = _mm_set1_epi32(bstar);
  const __m128 vinf = _mm_set1_ps(INFINITY);
  __m128 vmin = vinf;
  __m128i acc = _mm_setzero_si128();
  for (int j0 = 0; j0 < n2; j0 += 4) {
    const __m128i b = _mm_load_si128((const __m128i *)(const void *)(Bn + j0));
    const __m128 lo = _mm_castsi128_ps(_mm_cmplt_epi32(b, vb));
    const __m128 e0 = _mm_sub_ps(_mm_load_ps(c->h0 + j0), h0);
    const __m128 e1 = _mm_sub_ps(_mm_load_ps(c->h1 + j0), h1);
    const __m128 e2 = _mm_sub_ps(_mm_load_ps(c->h2 + j0), h2);
    const __m128 hs = _mm_add_ps(_mm_add_ps(_mm_mul_ps(e0, e0), _mm_mul_ps(e1, e1)), _mm_mul_ps(e2, e2));
    _mm_store_ps(H + j0, hs);
    vmin = _mm_min_ps(vmin, _mm_or_ps(_mm_and_ps(lo, hs), _mm_andnot_ps(lo, vinf)));
    acc = _mm_sub_epi32(acc, _mm_castps_si128(lo));
    unsigned in = (unsigned)_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(b, vb)));
    while (in) {
      const int j = j0 + __builtin_ctz(in);
      in &= in - 1;
      ring[nr++] = mm_flow_scan_key(D[j], cidx[j]);
    }
  }
  vmin = _mm_min_ps(vmin, _mm_shuffle_ps(vmin, vmin, _MM_SHUFFLE(1, 0, 3, 2)));
  vmin = _mm_min_ps(vmin, _mm_shuffle_ps(vmin, vmin, _MM_SHUFFLE(2, 3, 0, 1)));
  const float m = _mm_cvtss_f32(vmin);
  const __m128 vm = _mm_set1_ps(m);
  for (int j0 = 0; j0 < n2; j0 += 4) {
    const __m128i b = _mm_load_si128((const __m128i *)(const void *)(Bn + j0));
    unsigned at = (unsigned)_mm_movemask_ps(
        _mm_and_ps(_mm_castsi128_ps(_mm_cmplt_epi32(b, vb)), _mm_cmpeq_ps(_mm_load_ps(H + j0), vm)));
    while (at) {
      const int j = j0 + __builtin_ctz(at);
      at &= at - 1;
      const uint64_t key = mm_flow_scan_key(D[j], cidx[j]);
      best = key < best ? key : best;
    }
  }
  MM_FLOW_ALIGN int32_t v[4];
  _mm_store_si128((__m128i *)(void *)v, acc);
  *nlo = v[0] + v[1] + v[2] + v[3];
  *bh = best == UINT64_MAX ? INFINITY : m;
#else
  float m = INFINITY;
  int n = 0;
  for (int j = 0; j < n2; j++) {
    if (Bn[j] > bstar)
      continue;
    const uint64_t key = mm_flow_scan_key(D[j], cidx[j]);
    if (Bn[j] == bstar) {
      ring[nr++] = key;
      continue;
    }
    const float e0 = c->h0[j] - hq[0], e1 = c->h1[j] - hq[1], e2 = c->h2[j] - hq[2];
    H[j] = e0 * e0 + e1 * e1 + e2 * e2;
    n++;
    if (mm_flow_scan_less(H[j], key, m, best))
      m = H[j], best = key;
  }
  *nlo = n;
  *bh = m;
#endif
  *bk = best;
  return nr;
}

#endif
