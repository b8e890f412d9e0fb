/* k-d tree: iterative build (explicit stack, quickselect on the coordinate arrays),
 * iterative best-first-by-side search with a bounded max-heap. */
#include "mm_kdtree.h"
#include <math.h>
#include "mm_error.h"

size_t mm_kd_work_size(int cap)
{
  if (cap <= 0)
    return 0;
  return 3 * ((size_t)cap + MM_KD_LEAF) * sizeof(float) + (size_t)cap * sizeof(int32_t) +
         (size_t)(2 * cap + 1) * sizeof(mm_kd_node_t);
}

/* Next piece of the caller's work area (sizes are multiples of 4 bytes). */
static void *carve(unsigned char **p, size_t n)
{
  void *r = *p;
  *p += n;
  return r;
}

int mm_kd_init(mm_kdtree_t *t, int cap, void *work, size_t work_len)
{
  if (!t || !work || cap <= 0)
    return MM_EINVAL;
  if (work_len < mm_kd_work_size(cap))
    return MM_EFULL;
  t->cap = cap;
  t->n = 0;
  t->n_nodes = 0;
  t->max_nodes = 2 * cap + 1;
  unsigned char *p = (unsigned char *)work;
  t->nodes = carve(&p, (size_t)t->max_nodes * sizeof(mm_kd_node_t));
  /* each coordinate array is padded by one leaf so that a leaf scan can
   * always read MM_KD_LEAF values (a fixed trip count the compiler vectorises) */
  t->stride = cap + MM_KD_LEAF;
  t->xyz = carve(&p, 3 * (size_t)t->stride * sizeof(float));
  for (size_t i = 0; i < 3 * (size_t)t->stride; i++)
    t->xyz[i] = 0.0f;
  t->perm = carve(&p, (size_t)cap * sizeof(int32_t));
  return 0;
}

/* Hoare-style quickselect on the stored arrays (structure of arrays, the
 * permutation beside): [lo, hi) partially ordered so that slot k holds the
 * k-th smallest along axis d, smaller-or-equal before, greater-or-equal after. */
static void select_kth(mm_kdtree_t *t, int lo, int hi, int k, int d)
{
  float *X = t->xyz, *Y = X + t->stride, *Z = Y + t->stride;
  const float *key = d == 0 ? X : (d == 1 ? Y : Z);
  int32_t *perm = t->perm;
  int l = lo, r = hi - 1;
  while (l < r) {
    float pivot = key[(l + r) / 2];
    int i = l, j = r;
    while (i <= j) {
      while (key[i] < pivot)
        i++;
      while (key[j] > pivot)
        j--;
      if (i <= j) {
        float tx = X[i], ty = Y[i], tz = Z[i];
        int32_t tp = perm[i];
        X[i] = X[j], Y[i] = Y[j], Z[i] = Z[j], perm[i] = perm[j];
        X[j] = tx, Y[j] = ty, Z[j] = tz, perm[j] = tp;
        i++;
        j--;
      }
    }
    if (k <= j)
      r = j;
    else if (k >= i)
      l = i;
    else
      break;
  }
}

int mm_kd_build(mm_kdtree_t *t, const mm_cloud_point_t *pts, int n)
{
  if (!t || (n > 0 && !pts) || n < 0)
    return MM_EINVAL;
  if (n > t->cap)
    return MM_EFULL;
  t->n = n;
  t->n_nodes = 0;
  if (n == 0)
    return 0;
  float *X = t->xyz, *Y = X + t->stride, *Z = Y + t->stride;
  for (int i = 0; i < n; i++) {
    t->perm[i] = i; /* structure of arrays from the start: the build sorts them */
    X[i] = pts[i].x;
    Y[i] = pts[i].y;
    Z[i] = pts[i].z;
  }
  int stack[MM_KD_MAX_DEPTH];
  int sp = 0;
  mm_kd_node_t *root = &t->nodes[t->n_nodes++];
  root->lo = 0;
  root->hi = n;
  stack[sp++] = 0;
  while (sp > 0) {
    mm_kd_node_t *nd = &t->nodes[stack[--sp]];
    int lo = nd->lo, hi = nd->hi;
    nd->left = -1;
    nd->dim = 0;
    nd->split = 0.0f;
    if (hi - lo <= MM_KD_LEAF || t->n_nodes + 2 > t->max_nodes || sp + 2 > MM_KD_MAX_DEPTH)
      continue;
    float mn[3] = {X[lo], Y[lo], Z[lo]}, mx[3] = {X[lo], Y[lo], Z[lo]};
    for (int i = lo + 1; i < hi; i++) { /* branch-free min/max: vectorises */
      mn[0] = X[i] < mn[0] ? X[i] : mn[0];
      mx[0] = X[i] > mx[0] ? X[i] : mx[0];
      mn[1] = Y[i] < mn[1] ? Y[i] : mn[1];
      mx[1] = Y[i] > mx[1] ? Y[i] : mx[1];
      mn[2] = Z[i] < mn[2] ? Z[i] : mn[2];
      mx[2] = Z[i] > mx[2] ? Z[i] : mx[2];
    }
    int dim = 0;
    for (int d = 1; d < 3; d++)
      if (mx[d] - mn[d] > mx[dim] - mn[dim])
        dim = d;
    if (!(mx[dim] > mn[dim]))
      continue; /* all points coincide: keep as one leaf */
    int mid = (lo + hi) / 2;
    select_kth(t, lo, hi, mid, dim);
    nd->dim = dim;
    nd->split = (dim == 0 ? X : (dim == 1 ? Y : Z))[mid];
    nd->left = t->n_nodes;
    mm_kd_node_t *l = &t->nodes[t->n_nodes++];
    mm_kd_node_t *r = &t->nodes[t->n_nodes++];
    l->lo = lo;
    l->hi = mid;
    r->lo = mid;
    r->hi = hi;
    stack[sp++] = nd->left;
    stack[sp++] = nd->left + 1;
  }
  return 0;
}

/* (d2, idx) lexicographic order: the total order K nearest is defined by. */
/* Max-heap on (d2, idx) of at most k entries. */
static inline void heap_offer(mm_kd_hit_t *h, int *cnt, int k, float d2, int32_t idx)
{
  int i;
  if (*cnt < k) {
    i = (*cnt)++;
    while (i > 0) {
      int p = (i - 1) / 2;
      if (!mm_kd_hit_less(h[p].d2, h[p].idx, d2, idx))
        break;
      h[i] = h[p];
      i = p;
    }
    h[i].d2 = d2;
    h[i].idx = idx;
    return;
  }
  if (!mm_kd_hit_less(d2, idx, h[0].d2, h[0].idx))
    return;
  i = 0;
  for (;;) {
    int c = 2 * i + 1;
    if (c >= k)
      break;
    if (c + 1 < k && mm_kd_hit_less(h[c].d2, h[c].idx, h[c + 1].d2, h[c + 1].idx))
      c++;
    if (!mm_kd_hit_less(d2, idx, h[c].d2, h[c].idx))
      break;
    h[i] = h[c];
    i = c;
  }
  h[i].d2 = d2;
  h[i].idx = idx;
}

void mm_kd_heap_offer(mm_kd_hit_t *h, int *cnt, int k, float d2, int32_t idx)
{
  heap_offer(h, cnt, k, d2, idx);
}

/* Heap -> ascending order, in place (heapsort's second phase). */
void mm_kd_heap_sort(mm_kd_hit_t *h, int cnt)
{
  for (int end = cnt - 1; end > 0; end--) {
    mm_kd_hit_t top = h[0];
    mm_kd_hit_t last = h[end];
    int i = 0;
    for (;;) {
      int c = 2 * i + 1;
      if (c >= end)
        break;
      if (c + 1 < end && mm_kd_hit_less(h[c].d2, h[c].idx, h[c + 1].d2, h[c + 1].idx))
        c++;
      if (!mm_kd_hit_less(last.d2, last.idx, h[c].d2, h[c].idx))
        break;
      h[i] = h[c];
      i = c;
    }
    h[i] = last;
    h[end] = top;
  }
}

/* Search with Arya & Mount's incremental distance: each stacked subtree
 * carries the squared distance from q to its cell (rd) built from the
 * per-axis offsets (off), a much tighter bound than the last split plane. */
typedef struct {
  int node;
  float rd;
  float off[3];
} kd_frame_t;

/* One step down the tree from node nd for query point q in frame fr: the
 * far child is pushed (with its incremental cell distance, Arya-Mount) when
 * that distance is within lim; returns the near child to continue with. */
static inline int kd_step(const mm_kd_node_t *nd, const float q[3], const kd_frame_t *fr, float lim,
                          kd_frame_t *stack, int *sp)
{
  float diff = q[nd->dim] - nd->split;
  int near = diff < 0.0f ? nd->left : nd->left + 1;
  int far = diff < 0.0f ? nd->left + 1 : nd->left;
  float old = fr->off[nd->dim];
  float rd = fr->rd - old * old + diff * diff;
  if (rd <= lim) {
    kd_frame_t *f2 = &stack[(*sp)++];
    f2->node = far;
    f2->rd = rd;
    f2->off[0] = fr->off[0];
    f2->off[1] = fr->off[1];
    f2->off[2] = fr->off[2];
    f2->off[nd->dim] = diff;
  }
  return near;
}

static int knn_core(const mm_kdtree_t *t, const float q[3], int k, mm_kd_hit_t *hits, int sort, float r2max)
{
  if (!t || !q || !hits || k <= 0)
    return MM_EINVAL;
  if (t->n == 0)
    return 0;
  if (k > t->n)
    k = t->n;
  int cnt = 0;
  kd_frame_t stack[MM_KD_MAX_DEPTH + 1];
  int sp = 0;
  stack[sp].node = 0;
  stack[sp].rd = 0.0f;
  stack[sp].off[0] = stack[sp].off[1] = stack[sp].off[2] = 0.0f;
  sp++;
  while (sp > 0) {
    kd_frame_t fr = stack[--sp];
    if (fr.rd > r2max || (cnt == k && fr.rd > hits[0].d2))
      continue;
    int ni = fr.node;
    for (;;) {
      const mm_kd_node_t *nd = &t->nodes[ni];
      if (nd->left < 0) {
        /* chunks of MM_KD_LEAF (a leaf of coincident points may be larger) */
        for (int lo = nd->lo; lo < nd->hi; lo += MM_KD_LEAF) {
          float d2s[MM_KD_LEAF];
          const float *xs = t->xyz + lo, *ys = xs + t->stride, *zs = ys + t->stride;
          const int m = nd->hi - lo < MM_KD_LEAF ? nd->hi - lo : MM_KD_LEAF;
          for (int i = 0; i < MM_KD_LEAF; i++) { /* past m: padding or the next leaf, ignored */
            float dx = xs[i] - q[0], dy = ys[i] - q[1], dz = zs[i] - q[2];
            d2s[i] = dx * dx + dy * dy + dz * dz;
          }
          for (int i = 0; i < m; i++) {
            float lim = cnt == k ? hits[0].d2 : r2max;
            if (d2s[i] <= lim && d2s[i] <= r2max)
              heap_offer(hits, &cnt, k, d2s[i], t->perm[lo + i]);
          }
        }
        break;
      }
      ni = kd_step(nd, q, &fr, cnt < k ? r2max : fminf(r2max, hits[0].d2), stack, &sp);
    }
  }
  if (sort)
    mm_kd_heap_sort(hits, cnt);
  return cnt;
}

int mm_kd_knn(const mm_kdtree_t *t, const float q[3], int k, mm_kd_hit_t *hits)
{
  return knn_core(t, q, k, hits, 1, INFINITY);
}

int mm_kd_knn_set(const mm_kdtree_t *t, const float q[3], int k, mm_kd_hit_t *hits)
{
  return knn_core(t, q, k, hits, 0, INFINITY);
}

int mm_kd_knn_within(const mm_kdtree_t *t, const float q[3], int k, float r2max, mm_kd_hit_t *hits)
{
  return knn_core(t, q, k, hits, 0, r2max);
}

/* The k-th smallest value of a[0..n) (0 < k <= n), a left unchanged;
 * t1, t2: n floats each. Quickselect whose rounds are branch-free counts
 * and compactions (a data-dependent branch per element mispredicts half the
 * time); three-way, so equal values cannot stall it. */
static float kth_value(const float *a, int n, int k, float *t1, float *t2)
{
  const float *src = a;
  float *dst = t1;
  while (n > 8) {
    float x = src[0], y = src[n / 2], z = src[n - 1];
    float p = x < y ? (y < z ? y : (x < z ? z : x)) : (x < z ? x : (y < z ? z : y)); /* median of 3 */
    int lt = 0, eq = 0;
    for (int i = 0; i < n; i++) {
      lt += src[i] < p;
      eq += src[i] == p;
    }
    int m = 0;
    if (k <= lt) {
      for (int i = 0; i < n; i++) {
        dst[m] = src[i];
        m += src[i] < p;
      }
    } else if (k <= lt + eq) {
      return p;
    } else {
      for (int i = 0; i < n; i++) {
        dst[m] = src[i];
        m += src[i] > p;
      }
      k -= lt + eq;
    }
    n = m;
    src = dst;
    dst = dst == t1 ? t2 : t1;
  }
  float v[8] = {0};
  for (int i = 0; i < n; i++) { /* insertion sort of the last few */
    float x = src[i];
    int j = i;
    while (j > 0 && v[j - 1] > x) {
      v[j] = v[j - 1];
      j--;
    }
    v[j] = x;
  }
  return v[k - 1];
}

float mm_kd_kth_d2(const mm_kdtree_t *t, const float q[3], int k, float r2max)
{
  if (!t || !q || k <= 0 || k > MM_KD_KTH_MAX || t->n < k)
    return -1.0f;
  /* the candidates' d2 below the running K-th (tau) pile up in buf; when it
   * fills, a selection keeps the K smallest and lowers tau */
  float buf[2 * MM_KD_KTH_MAX + MM_KD_LEAF]; /* a leaf appends at most MM_KD_LEAF past cap */
  float t1[2 * MM_KD_KTH_MAX + MM_KD_LEAF], t2[2 * MM_KD_KTH_MAX + MM_KD_LEAF];
  const int cap = 2 * k;
  int nb = 0, full = 0;
  float tau = r2max;
  kd_frame_t stack[MM_KD_MAX_DEPTH + 1];
  int sp = 0;
  stack[sp].node = 0;
  stack[sp].rd = 0.0f;
  stack[sp].off[0] = stack[sp].off[1] = stack[sp].off[2] = 0.0f;
  sp++;
  while (sp > 0) {
    kd_frame_t fr = stack[--sp];
    if (fr.rd > tau)
      continue;
    int ni = fr.node;
    for (;;) {
      const mm_kd_node_t *nd = &t->nodes[ni];
      if (nd->left < 0) {
        for (int lo = nd->lo; lo < nd->hi; lo += MM_KD_LEAF) {
          float d2s[MM_KD_LEAF];
          const float *xs = t->xyz + lo, *ys = xs + t->stride, *zs = ys + t->stride;
          const int m = nd->hi - lo < MM_KD_LEAF ? nd->hi - lo : MM_KD_LEAF;
          for (int i = 0; i < MM_KD_LEAF; i++) {
            float dx = xs[i] - q[0], dy = ys[i] - q[1], dz = zs[i] - q[2];
            d2s[i] = dx * dx + dy * dy + dz * dz;
          }
          for (int i = 0; i < m; i++) { /* branch-free append */
            buf[nb] = d2s[i];
            nb += full ? d2s[i] < tau : d2s[i] <= tau;
          }
          if (nb >= (full ? cap : k)) { /* keep the k smallest values */
            tau = kth_value(buf, nb, k, t1, t2);
            int m = 0;
            for (int i = 0; i < nb; i++) {
              buf[m] = buf[i];
              m += buf[i] < tau;
            }
            while (m < k)
              buf[m++] = tau;
            nb = k;
            full = 1;
          }
        }
        break;
      }
      ni = kd_step(nd, q, &fr, tau, stack, &sp);
    }
  }
  if (nb < k)
    return -1.0f;
  return kth_value(buf, nb, k, t1, t2);
}

int mm_kd_radius(const mm_kdtree_t *t, const float q[3], float r2, mm_kd_hit_t *hits, int cap)
{
  if (!t || !q || (cap > 0 && !hits) || cap < 0)
    return MM_EINVAL;
  if (t->n == 0)
    return 0;
  int found = 0;
  int stack[MM_KD_MAX_DEPTH + 1];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    const mm_kd_node_t *nd = &t->nodes[stack[--sp]];
    if (nd->left < 0) {
      for (int i = nd->lo; i < nd->hi; i++) {
        const float c[3] = {t->xyz[i], t->xyz[t->stride + i], t->xyz[2 * (size_t)t->stride + i]};
        float d2 = mm_kd_d2(c, q);
        if (d2 <= r2) {
          if (found < cap) {
            hits[found].idx = t->perm[i];
            hits[found].d2 = d2;
          }
          found++;
        }
      }
      continue;
    }
    float diff = q[nd->dim] - nd->split;
    if (diff < 0.0f) {
      if (diff * diff <= r2)
        stack[sp++] = nd->left + 1;
      stack[sp++] = nd->left;
    } else {
      if (diff * diff <= r2)
        stack[sp++] = nd->left;
      stack[sp++] = nd->left + 1;
    }
  }
  return found;
}

int mm_kd_gather(const mm_kdtree_t *t, const float c[3], float r2, float *xs, float *ys, float *zs,
                 int32_t *idx, float *d2, int cap)
{
  if (!t || !c || cap < 0 || (cap > 0 && (!xs || !ys || !zs || !idx || !d2)))
    return MM_EINVAL;
  if (t->n == 0)
    return 0;
  int found = 0;
  /* the same incremental cell distance as the K-nearest search prunes cells */
  kd_frame_t stack[MM_KD_MAX_DEPTH + 1];
  int sp = 0;
  stack[sp].node = 0;
  stack[sp].rd = 0.0f;
  stack[sp].off[0] = stack[sp].off[1] = stack[sp].off[2] = 0.0f;
  sp++;
  const float *X = t->xyz, *Y = X + t->stride, *Z = Y + t->stride;
  while (sp > 0) {
    kd_frame_t fr = stack[--sp];
    if (fr.rd > r2)
      continue;
    int ni = fr.node;
    for (;;) {
      const mm_kd_node_t *nd = &t->nodes[ni];
      if (nd->left < 0) {
        for (int i = nd->lo; i < nd->hi; i++) {
          float dx = X[i] - c[0], dy = Y[i] - c[1], dz = Z[i] - c[2];
          float e = dx * dx + dy * dy + dz * dz;
          if (e <= r2) {
            if (found < cap) {
              xs[found] = X[i];
              ys[found] = Y[i];
              zs[found] = Z[i];
              idx[found] = t->perm[i];
              d2[found] = e;
            }
            found++;
          }
        }
        break;
      }
      ni = kd_step(nd, c, &fr, r2, stack, &sp);
    }
  }
  return found;
}

int mm_kd_gather_shells(const mm_kdtree_t *t, const float c[3], float r2, int nshell, int32_t *slot,
                        uint8_t *shell, int *count, int cap)
{
  if (!t || !c || cap < 0 || nshell < 1 || nshell > 256 || !count || (cap > 0 && (!slot || !shell)) ||
      !(r2 > 0.0f))
    return MM_EINVAL;
  for (int i = 0; i < nshell; i++)
    count[i] = 0;
  if (t->n == 0)
    return 0;
  int found = 0;
  const float sscale = (float)nshell / r2, smax = (float)(nshell - 1);
  kd_frame_t stack[MM_KD_MAX_DEPTH + 1];
  int sp = 0;
  stack[sp].node = 0;
  stack[sp].rd = 0.0f;
  stack[sp].off[0] = stack[sp].off[1] = stack[sp].off[2] = 0.0f;
  sp++;
  const float *X = t->xyz, *Y = X + t->stride, *Z = Y + t->stride;
  while (sp > 0) {
    kd_frame_t fr = stack[--sp];
    if (fr.rd > r2)
      continue;
    int ni = fr.node;
    for (;;) {
      const mm_kd_node_t *nd = &t->nodes[ni];
      if (nd->left < 0) {
        /* chunks of MM_KD_LEAF (fixed trip count: the distances and shells
         * vectorise; the arrays are padded), then a branch-free compaction */
        for (int lo = nd->lo; lo < nd->hi; lo += MM_KD_LEAF) {
          float e[MM_KD_LEAF];
          int sh[MM_KD_LEAF];
          const int m = nd->hi - lo < MM_KD_LEAF ? nd->hi - lo : MM_KD_LEAF;
          for (int i = 0; i < MM_KD_LEAF; i++) {
            float dx = X[lo + i] - c[0], dy = Y[lo + i] - c[1], dz = Z[lo + i] - c[2];
            e[i] = dx * dx + dy * dy + dz * dz;
            float sf = e[i] * sscale;
            sh[i] = (int)(sf < smax ? sf : smax);
          }
          if (found + m <= cap) {
            for (int i = 0; i < m; i++) {
              const int in = e[i] <= r2;
              slot[found] = lo + i; /* overwritten by the next when out */
              shell[found] = (uint8_t)sh[i];
              count[sh[i]] += in;
              found += in;
            }
          } else {
            for (int i = 0; i < m; i++) {
              if (!(e[i] <= r2))
                continue;
              if (found < cap) {
                slot[found] = lo + i;
                shell[found] = (uint8_t)sh[i];
                count[sh[i]]++;
              }
              found++;
            }
          }
        }
        break;
      }
      ni = kd_step(nd, c, &fr, r2, stack, &sp);
    }
  }
  return found;
}

int mm_kd_knn_brute(const mm_cloud_point_t *pts, int n, const float q[3], int k, mm_kd_hit_t *hits)
{
  if ((!pts && n > 0) || !q || !hits || k <= 0 || n < 0)
    return MM_EINVAL;
  if (k > n)
    k = n;
  int cnt = 0;
  for (int i = 0; i < n; i++) {
    float p[3] = {pts[i].x, pts[i].y, pts[i].z};
    heap_offer(hits, &cnt, k, mm_kd_d2(p, q), i);
  }
  mm_kd_heap_sort(hits, cnt);
  return cnt;
}
