/* mm_kdtree: a 3D k-d tree over a point cloud's XYZ for the K-nearest and
 * radius queries of the 3D motion flow (thesis section 2.2).
 *
 * Contract:
 * - All storage is the caller's (mm_kd_work_size); build and queries
 *   allocate nothing. A build copies the coordinates (reordered for cache
 *   locality), so the cloud may change afterwards.
 * - Median splits on the widest axis, leaves of up to MM_KD_LEAF points.
 * - K nearest is defined exactly: the K smallest (squared distance, index)
 *   pairs in lexicographic order, returned ascending. Ties are therefore
 *   broken by the smaller point index, so the result equals an exhaustive
 *   search's (mm_kd_knn_brute) bit for bit.
 * - Distances are float squared Euclidean, computed by mm_kd_d2 in both.
 * Errors: MM_EINVAL, MM_EFULL (more points than the tree was sized for). */
#ifndef MM_KDTREE_H
#define MM_KDTREE_H

#include <stddef.h>
#include <stdint.h>
#include "mm_voxel.h"

#define MM_KD_LEAF 32
#define MM_KD_MAX_DEPTH 64

typedef struct {
  int32_t idx;   /* index into the cloud the tree was built from */
  float d2;      /* squared distance */
} mm_kd_hit_t;

typedef struct {
  float split;
  int32_t lo, hi;     /* range in the reordered arrays */
  int32_t left;       /* child index (right = left + 1), -1 for a leaf */
  int32_t dim;
} mm_kd_node_t;

typedef struct {
  int cap, n, n_nodes, max_nodes;
  int stride;          /* cap + MM_KD_LEAF: distance between the x, y and z arrays */
  float *xyz;          /* reordered coordinates: x[stride], y[stride], z[stride] */
  int32_t *perm;       /* reordered slot -> cloud index */
  mm_kd_node_t *nodes;
} mm_kdtree_t;

static inline float mm_kd_d2(const float *a, const float *b)
{
  float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

/* The K-nearest bookkeeping, shared with mm_vgrid: (d2, idx) order, a
 * bounded max-heap of k entries, and its in-place ascending sort. */
static inline int mm_kd_hit_less(float d2a, int32_t ia, float d2b, int32_t ib)
{
  return d2a < d2b || (d2a == d2b && ia < ib);
}
void mm_kd_heap_offer(mm_kd_hit_t *h, int *cnt, int k, float d2, int32_t idx);
void mm_kd_heap_sort(mm_kd_hit_t *h, int cnt);

size_t mm_kd_work_size(int cap);
int mm_kd_init(mm_kdtree_t *t, int cap, void *work, size_t work_len);
/* Builds over pts[0..n). 0 or MM_E*. */
int mm_kd_build(mm_kdtree_t *t, const mm_cloud_point_t *pts, int n);
/* The k nearest points to q (k <= n), written ascending into hits.
 * Returns the count written (min(k, n)) or MM_E*. */
int mm_kd_knn(const mm_kdtree_t *t, const float q[3], int k, mm_kd_hit_t *hits);
/* The same set in heap order (unsorted): cheaper when order does not matter. */
int mm_kd_knn_set(const mm_kdtree_t *t, const float q[3], int k, mm_kd_hit_t *hits);
/* The K nearest among the points within sqrt(r2max) (unsorted). When it
 * returns k, they are exactly the K nearest overall (nothing nearer was
 * outside the bound); fewer means the bound was too tight. A good bound for
 * a query q' after q: (sqrt(kth_d2(q)) + |q - q'|)^2 (triangle inequality). */
int mm_kd_knn_within(const mm_kdtree_t *t, const float q[3], int k, float r2max, mm_kd_hit_t *hits);
/* The k-th smallest squared distance from q (k <= MM_KD_KTH_MAX), counting
 * only points within sqrt(r2max) (INFINITY: all): the largest d2 of
 * mm_kd_knn's result, without building the set. -1 when fewer than k
 * points are within the bound (or on bad arguments). */
#define MM_KD_KTH_MAX 256
float mm_kd_kth_d2(const mm_kdtree_t *t, const float q[3], int k, float r2max);
/* Up to cap points within sqrt(r2) of q (unordered). Returns the number
 * found in total (may exceed cap; only cap are written). */
int mm_kd_radius(const mm_kdtree_t *t, const float q[3], float r2, mm_kd_hit_t *hits, int cap);
/* Every point within sqrt(r2) of c, as structure of arrays (xs, ys, zs: the
 * tree's stored coordinates, idx: cloud indices, d2: squared distances to c),
 * up to cap. Returns the number found (may exceed cap; only cap are written). */
int mm_kd_gather(const mm_kdtree_t *t, const float c[3], float r2, float *xs, float *ys, float *zs,
                 int32_t *idx, float *d2, int cap);
/* Every point within sqrt(r2) of c (r2 > 0) as tree slots (indices into the
 * stored arrays: xyz[slot], xyz[stride + slot], ..., perm[slot]) with its
 * distance shell, min(floor(d2 * nshell / r2), nshell - 1) (1 <= nshell <=
 * 256), counted into count[nshell], up to cap (counts cover the written
 * ones). Returns the number found (may exceed cap) or MM_EINVAL. */
int mm_kd_gather_shells(const mm_kdtree_t *t, const float c[3], float r2, int nshell, int32_t *slot,
                        uint8_t *shell, int *count, int cap);
/* Exhaustive reference over pts[0..n), same definition as mm_kd_knn. */
int mm_kd_knn_brute(const mm_cloud_point_t *pts, int n, const float q[3], int k, mm_kd_hit_t *hits);

#endif
