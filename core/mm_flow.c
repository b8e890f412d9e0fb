/* 3D motion flow, see mm_flow.h for the pipeline and its choices. */
#include "mm_flow.h"
#include <math.h>
#include <string.h>
#include "mm_error.h"
#include "mm_flow_scan.h"

#ifndef MM_FLOW_GUESS
#define MM_FLOW_GUESS 0.5f
#endif

void mm_flow_defaults(mm_flow_cfg_t *cfg)
{
  cfg->leaf = 0.02f;
  cfg->k = 50;
  cfg->min_speed = 0.3f;
  cfg->iso_speed = 0.75f;
  cfg->iso_radius = 0.05f;
  cfg->reciprocal = true;
  cfg->reject_slow = true;
  cfg->reject_isolated = true;
  cfg->brute_force = false;
}

static size_t align16(size_t n) { return (n + 15u) & ~(size_t)15u; }

size_t mm_flow_work_size(const mm_flow_cfg_t *cfg, int cap)
{
  (void)cfg; /* sizes depend on cap only today; cfg keeps the door open */
  if (cap <= 0)
    return 0;
  size_t c = (size_t)cap;
  return align16(mm_voxel_work_size(cap)) +
         2 * (align16(c * sizeof(mm_cloud_point_t)) + align16(3 * c * sizeof(float)) +
              align16(mm_kd_work_size(cap))) +
         3 * align16(c * sizeof(int32_t)) + align16(c * sizeof(float)) +
         /* a tile's candidates x y z index and HSV (padded to whole chunks),
            the gathered ones (tree slots), HSV in tree order (2 x 3), a query's lanes (d2,
            HSV distance, bin; padded), shell bytes and ring keys */
         10 * align16((c + MM_FLOW_CHUNK) * sizeof(float)) + 7 * align16(c * sizeof(float)) + align16(c) +
         align16(c * sizeof(uint64_t)) + align16(c + MM_FLOW_CHUNK + 16);
}

static void *carve(unsigned char **p, size_t n)
{
  void *r = *p;
  *p += align16(n);
  return r;
}

int mm_flow_init(mm_flow_t *f, const mm_flow_cfg_t *cfg, int cap, void *work, size_t work_len)
{
  if (!f || !cfg || !work || cap <= 0 || cfg->k <= 0 || cfg->k > MM_FLOW_MAX_K ||
      !isfinite(cfg->leaf) || !(cfg->iso_radius >= 0.0f))
    return MM_EINVAL;
  if (work_len < mm_flow_work_size(cfg, cap))
    return MM_EFULL;
  f->cfg = *cfg;
  f->cap = cap;
  unsigned char *p = (unsigned char *)work;
  size_t vw = mm_voxel_work_size(cap);
  int rc = mm_voxel_init(&f->vox, cfg->leaf > 0.0f ? cfg->leaf : 1.0f, cap, carve(&p, vw), vw);
  if (rc)
    return rc;
  for (int i = 0; i < 2; i++) {
    f->cl[i].pts = (mm_cloud_point_t *)carve(&p, (size_t)cap * sizeof(mm_cloud_point_t));
    f->cl[i].cap = cap;
    f->cl[i].n = 0;
    f->cl[i].utime = 0;
    f->hsv[i] = (float *)carve(&p, 3 * (size_t)cap * sizeof(float));
    size_t kw = mm_kd_work_size(cap);
    rc = mm_kd_init(&f->tree[i], cap, carve(&p, kw), kw);
    if (rc)
      return rc;
  }
  f->t2s = (int32_t *)carve(&p, (size_t)cap * sizeof(int32_t));
  f->s2t = (int32_t *)carve(&p, (size_t)cap * sizeof(int32_t));
  f->speed = (float *)carve(&p, (size_t)cap * sizeof(float));
  f->mark = (int32_t *)carve(&p, (size_t)cap * sizeof(int32_t));
  size_t cp = (size_t)cap + MM_FLOW_CHUNK;
  f->cx = (float *)carve(&p, cp * sizeof(float));
  f->cy = (float *)carve(&p, cp * sizeof(float));
  f->cz = (float *)carve(&p, cp * sizeof(float));
  f->cidx = (int32_t *)carve(&p, cp * sizeof(float));
  for (int i = 0; i < 3; i++)
    f->ch[i] = (float *)carve(&p, cp * sizeof(float));
  f->gslot = (int32_t *)carve(&p, (size_t)cap * sizeof(int32_t));
  for (int i = 0; i < 2; i++)
    for (int d = 0; d < 3; d++)
      f->th[i][d] = (float *)carve(&p, (size_t)cap * sizeof(float));
  f->cd = (float *)carve(&p, cp * sizeof(float));
  f->sh = (float *)carve(&p, cp * sizeof(float));
  f->sb = (uint8_t *)carve(&p, (size_t)cap);
  f->sbin = (int32_t *)carve(&p, cp * sizeof(int32_t));
  f->sb8 = (uint8_t *)carve(&p, cp + 16);
  f->kring = (uint64_t *)carve(&p, (size_t)cap * sizeof(uint64_t));
  mm_flow_reset(f);
  return 0;
}

void mm_flow_reset(mm_flow_t *f)
{
  f->cur = 0;
  f->have = 0;
  f->stats = (mm_flow_stats_t){0};
}

const mm_cloud_t *mm_flow_target(const mm_flow_t *f) { return &f->cl[f->cur]; }
const mm_cloud_t *mm_flow_source(const mm_flow_t *f) { return &f->cl[f->cur ^ 1]; }

void mm_flow_hsv_cone(uint8_t r8, uint8_t g8, uint8_t b8, float out[3])
{
  float r = r8 / 255.0f, g = g8 / 255.0f, b = b8 / 255.0f;
  float mx = fmaxf(r, fmaxf(g, b)), mn = fminf(r, fminf(g, b));
  float c = mx - mn; /* chroma = V * S */
  float h = 0.0f;    /* hue in sixths of a turn */
  if (c > 0.0f) {
    if (mx == r)
      h = fmodf((g - b) / c + 6.0f, 6.0f);
    else if (mx == g)
      h = (b - r) / c + 2.0f;
    else
      h = (r - g) / c + 4.0f;
  }
  float a = h * (float)(M_PI / 3.0);
  out[0] = c * cosf(a);
  out[1] = c * sinf(a);
  out[2] = mx;
}

/* The reference (brute_force): for every point of cloud a, among its k
 * nearest points of cloud b (XYZ, exhaustive search), the one nearest in HSV
 * (eq. 2.1). Ties in HSV go to the XYZ-nearer one (then the lower index),
 * i.e. the first in the K-nearest order. */
static void match(const mm_flow_t *f, int a, int b, int32_t *m, const int32_t *need)
{
  const mm_cloud_t *ca = &f->cl[a], *cb = &f->cl[b];
  mm_kd_hit_t hits[MM_FLOW_MAX_K];
  for (int i = 0; i < ca->n; i++) {
    if (need && need[i] < 0) {
      m[i] = -1;
      continue;
    }
    float q[3] = {ca->pts[i].x, ca->pts[i].y, ca->pts[i].z};
    int nh = mm_kd_knn_brute(cb->pts, cb->n, q, f->cfg.k, hits);
    const float *hq = &f->hsv[a][3 * i];
    int best = -1;
    float bd = INFINITY, bx = INFINITY;
    for (int j = 0; j < nh; j++) { /* hits may come in any order */
      float d = mm_kd_d2(hq, &f->hsv[b][3 * hits[j].idx]);
      if (d < bd || (d == bd && mm_kd_hit_less(hits[j].d2, hits[j].idx, bx, best))) {
        bd = d;
        bx = hits[j].d2;
        best = hits[j].idx;
      }
    }
    m[i] = best;
  }
}


/* Tree fallback for one query: its K nearest, then the HSV argmin. */
static int match_one_tree(const mm_kdtree_t *tb, const float q[3], int k, const float *hq, const float *hsv_b)
{
  mm_kd_hit_t h[MM_FLOW_MAX_K];
  int n = mm_kd_knn_set(tb, q, k, h);
  float bh = INFINITY;
  uint64_t bk = UINT64_MAX;
  for (int j = 0; j < n; j++) {
    uint64_t key = mm_flow_scan_key(h[j].d2, h[j].idx);
    float hs = mm_kd_d2(hq, &hsv_b[3 * h[j].idx]);
    if (mm_flow_scan_less(hs, key, bh, bk))
      bh = hs, bk = key;
  }
  return bk == UINT64_MAX ? -1 : (int)(uint32_t)bk;
}


/* The same matches as match() (eq. 2.1 with its tie rule), computed per tile:
 * the queries of one leaf of cloud a's tree share one candidate list from
 * cloud b. With c the centre of the tile's box, rk the distance of c's K-th
 * nearest in b (mm_kd_kth_d2) and hd the tile's radius, the triangle
 * inequality bounds every query q's K-th distance: kth(q) <= u(q) = rk +
 * |q - c|, and kth(q') + |q - q'| for the tile's previous query q'. So q's K
 * nearest lie within u(q) of q, hence within rk + 2 hd of c: one gather per
 * tile holds them all, ordered in shells of |p - c|^2 (counting sort), the
 * coordinates and HSV colours copied beside each other. Per query (queries
 * in a greedy nearest-neighbour chain, so q' is near): a tighter guess
 * kth(q') + |q - q'|/2 first (kept when at least K lie within it), else
 * u(q); over the shells that can hold points within it, every lane's d2 and
 * its bin in [0, u^2] (no compaction); the bin where the count reaches K by
 * bisection on whole-vector counts; the HSV minimum over the bins below,
 * the keys of that bin aside (the `want` smallest of them belong to the K
 * nearest: sorted directly). Exact by construction; 0.1% slack on the
 * bounds covers rounding, and the tree search is the fallback should a
 * bound come up short. */
static void match_tiled(mm_flow_t *f, int a, int b, int32_t *m, const int32_t *need)
{
  const mm_kdtree_t *ta = &f->tree[a], *tb = &f->tree[b];
  const int k = f->cfg.k < tb->n ? f->cfg.k : tb->n;
  const float *ax = ta->xyz, *ay = ax + ta->stride, *az = ay + ta->stride;
  const float *hsv_a = f->hsv[a], *hsv_b = f->hsv[b];
  float *cx = f->cx, *cy = f->cy, *cz = f->cz, *sd = f->cd, *sh = f->sh;
  float *ch0 = f->ch[0], *ch1 = f->ch[1], *ch2 = f->ch[2];
  int32_t *cidx = f->cidx, *gslot = f->gslot;
  uint8_t *sb = f->sb;
  int32_t *sbin = f->sbin;
  uint8_t *sb8 = f->sb8;
  uint64_t *rk_keys = f->kring;
  float lk = -1.0f, lq[3] = {0.0f, 0.0f, 0.0f}; /* the last query's K-th and position */
  for (int ni = 0; ni < ta->n_nodes; ni++) {
    const mm_kd_node_t *nd = &ta->nodes[ni];
    if (nd->left >= 0)
      continue;
    float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
    int any = 0;
    for (int i = nd->lo; i < nd->hi; i++) {
      int qi = ta->perm[i];
      if (need && need[qi] < 0) {
        m[qi] = -1;
        continue;
      }
      any = 1;
      const float q[3] = {ax[i], ay[i], az[i]};
      for (int d = 0; d < 3; d++) {
        mn[d] = q[d] < mn[d] ? q[d] : mn[d];
        mx[d] = q[d] > mx[d] ? q[d] : mx[d];
      }
    }
    if (!any)
      continue;
    const float c[3] = {0.5f * (mn[0] + mx[0]), 0.5f * (mn[1] + mx[1]), 0.5f * (mn[2] + mx[2])};
    float hd2 = 0.0f;
    for (int i = nd->lo; i < nd->hi; i++) {
      const float q[3] = {ax[i], ay[i], az[i]};
      float d2 = mm_kd_d2(q, c);
      hd2 = d2 > hd2 ? d2 : hd2;
    }
    /* c's K-th distance, bounded by the last query's (exact when it finds K) */
    float kc = -1.0f;
    if (lk >= 0.0f) {
      float r = (sqrtf(lk) + sqrtf(mm_kd_d2(c, lq))) * 1.001f + 1e-6f;
      kc = mm_kd_kth_d2(tb, c, k, r * r);
    }
    if (kc < 0.0f)
      kc = mm_kd_kth_d2(tb, c, k, INFINITY);
    const float rk = sqrtf(kc);
    const float rr = (rk + 2.0f * sqrtf(hd2)) * 1.001f + 1e-6f;
    const float rr2 = rr * rr;
    /* gathered with their shells of |p - c|^2 (MM_FLOW_SHELLS equal steps of
     * [0, rr2]), then ordered by shell (counting sort): a query q only needs
     * the shells up to (u(q) + |q - c|)^2 */
    int start[MM_FLOW_SHELLS + 1];
    const int nc = mm_kd_gather_shells(tb, c, rr2, MM_FLOW_SHELLS, gslot, sb, start + 1, tb->n);
    const float sscale = (float)MM_FLOW_SHELLS / rr2;
    start[0] = 0;
    for (int sh = 0; sh < MM_FLOW_SHELLS; sh++)
      start[sh + 1] += start[sh];
    {
      int pos[MM_FLOW_SHELLS];
      memcpy(pos, start, sizeof pos);
      const float *bx = tb->xyz, *by = bx + tb->stride, *bz = by + tb->stride;
      const float *t0 = f->th[b][0], *t1 = f->th[b][1], *t2 = f->th[b][2];
      for (int j = 0; j < nc; j++) {
        const int o = pos[sb[j]]++, i = gslot[j];
        cx[o] = bx[i], cy[o] = by[i], cz[o] = bz[i], cidx[o] = tb->perm[i];
        ch0[o] = t0[i], ch1[o] = t1[i], ch2[o] = t2[i]; /* colours beside, tile-local */
      }
    }
    /* pad to whole chunks with far-away sentinels (never within a bound) */
    const int ncp = (nc + MM_FLOW_CHUNK - 1) / MM_FLOW_CHUNK * MM_FLOW_CHUNK;
    for (int j = nc; j < ncp; j++)
      cx[j] = cy[j] = cz[j] = 1e18f, cidx[j] = -1, ch0[j] = ch1[j] = ch2[j] = 0.0f;
    /* the tile's queries as a greedy nearest-neighbour chain, so that the
     * previous query's exact K-th distance gives a tight bound (kth(q') +
     * |q - q'|) */
    int32_t order[MM_KD_LEAF];
    const int32_t *ord = order;
    int nq = 0;
    if (nd->hi - nd->lo <= MM_KD_LEAF) {
      int left[MM_KD_LEAF];
      int nl = nd->hi - nd->lo;
      for (int i = 0; i < nl; i++)
        left[i] = nd->lo + i;
      float cur[3] = {c[0], c[1], c[2]};
      while (nl > 0) {
        int bi = 0;
        float bd = INFINITY;
        for (int j = 0; j < nl; j++) {
          const float p[3] = {ax[left[j]], ay[left[j]], az[left[j]]};
          float d2 = mm_kd_d2(p, cur);
          if (d2 < bd)
            bd = d2, bi = j;
        }
        int i = left[bi];
        left[bi] = left[--nl];
        order[nq++] = ta->perm[i];
        cur[0] = ax[i], cur[1] = ay[i], cur[2] = az[i];
      }
    } else { /* a leaf of coincident points can be larger: taken as it is */
      ord = &ta->perm[nd->lo];
      nq = nd->hi - nd->lo;
    }
    const mm_cloud_point_t *pa = f->cl[a].pts;
    float pk = -1.0f, prev[3] = {0.0f, 0.0f, 0.0f};
    for (int oi = 0; oi < nq; oi++) {
      int qi = ord[oi];
      if (need && need[qi] < 0)
        continue;
      const float q[3] = {pa[qi].x, pa[qi].y, pa[qi].z};
      const float *hq = &hsv_a[3 * qi];
      const float dc = sqrtf(mm_kd_d2(q, c));
      /* ub bounds kth(q) for sure; ug is a tighter guess tried first: when
       * at least K candidates lie within it, the K nearest all do (exact),
       * and the scan is shorter and holds fewer points; else rescan with ub */
      float ub = rk + dc, ug = ub;
      if (pk >= 0.0f) {
        const float sp = sqrtf(pk), dp = sqrtf(mm_kd_d2(q, prev));
        ub = sp + dp < ub ? sp + dp : ub;
        ug = sp + MM_FLOW_GUESS * dp < ub ? sp + MM_FLOW_GUESS * dp : ub;
      }
      int ns, nend = 0;
      float u2, scale;
      const mm_flow_scan_cand_t cd = {cx, cy, cz, ch0, ch1, ch2};
      for (int pass = 0;; pass++) {
        const float u = (pass ? ub : ug) * 1.001f + 1e-6f;
        u2 = u * u;
        /* the shells that can hold a point within u of q */
        const float lim = (u + dc) * 1.001f + 1e-6f;
        int shl = (int)(lim * lim * sscale);
        shl = shl < MM_FLOW_SHELLS - 1 ? shl : MM_FLOW_SHELLS - 1;
        nend = (start[shl + 1] + MM_FLOW_CHUNK - 1) / MM_FLOW_CHUNK * MM_FLOW_CHUNK;
        /* 1. every lane's d2 and bin (MM_FLOW_BINS equal steps of [0, u^2]:
         * equal areas on a surface, so even counts) */
        scale = (float)MM_FLOW_BINS / u2;
        ns = mm_flow_scan_bin(&cd, nend, q, u2, scale, sd, sbin);
        if (ns >= k || pass || !(ug < ub))
          break;
      }
      mm_flow_scan_pack(sbin, nend, sb8);
      if (ns < k) { /* cannot happen by the bound; kept exact regardless */
        m[qi] = match_one_tree(tb, q, k, hq, hsv_b);
        pk = -1.0f;
        continue;
      }
      /* 2. the K-th: the bin map is monotonic in d2, so the K nearest are every
       * lane of the bins below the first bin bstar where the count reaches K,
       * plus the `want` smallest keys of that bin (a handful: sorted
       * directly); bstar by bisection on whole-vector counts */
      int blo = 0, bhi = MM_FLOW_BINS - 1, chi = ns;
      while (blo < bhi) {
        const int mid = (blo + bhi) / 2, cm = mm_flow_scan_count_le(sb8, nend, mid);
        if (cm >= k)
          bhi = mid, chi = cm;
        else
          blo = mid + 1;
      }
      const int bstar = blo;
      /* 3. eq. 2.1 over the bins below: the HSV minimum, ties to the smaller
       * (d2, index) key; the ring (bin bstar) keys aside. Only the lanes
       * whose shell can hold a point of bin <= bstar (within rkq of q) are
       * visited; should rounding ever hide one of them (the counts tell),
       * all lanes are */
      float bh;
      uint64_t bk;
      int below;
      const float rkq = sqrtf((float)(bstar + 1) / scale) * 1.001f + 1e-6f;
      const float lim2 = (rkq + dc) * 1.001f + 1e-6f;
      int sh2 = (int)(lim2 * lim2 * sscale);
      sh2 = sh2 < MM_FLOW_SHELLS - 1 ? sh2 : MM_FLOW_SHELLS - 1;
      int n2 = (start[sh2 + 1] + MM_FLOW_CHUNK - 1) / MM_FLOW_CHUNK * MM_FLOW_CHUNK;
      n2 = n2 < nend ? n2 : nend;
      int nr = mm_flow_scan_hsv(&cd, sd, sbin, n2, hq, bstar, cidx, sh, rk_keys, &below, &bh, &bk);
      if (below + nr != chi)
        nr = mm_flow_scan_hsv(&cd, sd, sbin, nend, hq, bstar, cidx, sh, rk_keys, &below, &bh, &bk);
      const int want = k - below; /* 1..nr */
      if (want < nr) {
        if (nr <= 16) { /* insertion sort: the bin is small */
          for (int r = 1; r < nr; r++) {
            uint64_t x = rk_keys[r];
            int j = r;
            while (j > 0 && rk_keys[j - 1] > x) {
              rk_keys[j] = rk_keys[j - 1];
              j--;
            }
            rk_keys[j] = x;
          }
        } else {
          mm_flow_scan_select(rk_keys, nr, want);
        }
      }
      uint64_t top = 0;
      for (int r = 0; r < want; r++) {
        uint64_t key = rk_keys[r];
        top = key > top ? key : top;
        int32_t idx = (int32_t)(uint32_t)key;
        float hs = mm_kd_d2(hq, &hsv_b[3 * idx]);
        if (mm_flow_scan_less(hs, key, bh, bk))
          bh = hs, bk = key;
      }
      pk = mm_flow_scan_key_d2(top);
      lk = pk, lq[0] = q[0], lq[1] = q[1], lq[2] = q[2];
      prev[0] = q[0], prev[1] = q[1], prev[2] = q[2];
      m[qi] = bk == UINT64_MAX ? -1 : (int)(uint32_t)bk;
    }
  }
}

/* A mover is isolated when no other reciprocal target point within
 * iso_radius moves faster than iso_speed. Every neighbour counts (no cap);
 * the tree walk stops at the first fast one. */
static int isolated(const mm_flow_t *f, int t, const float q[3])
{
  const mm_cloud_t *ct = &f->cl[f->cur];
  const float r2 = f->cfg.iso_radius * f->cfg.iso_radius, vmin = f->cfg.iso_speed;
  if (f->cfg.brute_force) {
    for (int i = 0; i < ct->n; i++) {
      float p[3] = {ct->pts[i].x, ct->pts[i].y, ct->pts[i].z};
      if (i != t && f->speed[i] > vmin && mm_kd_d2(p, q) <= r2)
        return 0;
    }
    return 1;
  }
  const mm_kdtree_t *tr = &f->tree[f->cur];
  const float *X = tr->xyz, *Y = X + tr->stride, *Z = Y + tr->stride;
  int stack[MM_KD_MAX_DEPTH + 1];
  int sp = 0;
  if (tr->n > 0)
    stack[sp++] = 0;
  while (sp > 0) {
    const mm_kd_node_t *nd = &tr->nodes[stack[--sp]];
    if (nd->left < 0) {
      for (int i = nd->lo; i < nd->hi; i++) {
        float dx = X[i] - q[0], dy = Y[i] - q[1], dz = Z[i] - q[2];
        int j = tr->perm[i];
        if (dx * dx + dy * dy + dz * dz <= r2 && j != t && f->speed[j] > vmin)
          return 0;
      }
      continue;
    }
    float diff = q[nd->dim] - nd->split;
    if (diff * diff <= r2 || diff >= 0.0f)
      stack[sp++] = nd->left + 1;
    if (diff * diff <= r2 || diff < 0.0f)
      stack[sp++] = nd->left;
  }
  return 1;
}

static int compute(mm_flow_t *f, mm_flow_vec_t *out, int out_cap)
{
  int ti = f->cur, si = f->cur ^ 1;
  const mm_cloud_t *ct = &f->cl[ti], *cs = &f->cl[si];
  mm_flow_stats_t *st = &f->stats;
  *st = (mm_flow_stats_t){0};
  st->n_src = cs->n;
  st->n_tgt = ct->n;
  st->dt = (double)(ct->utime - cs->utime) * 1e-6;
  if (!(st->dt > 0.0))
    return MM_ERANGE;
  if (ct->n == 0 || cs->n == 0)
    return 0;
  if (f->cfg.brute_force)
    match(f, ti, si, f->t2s, NULL);
  else
    match_tiled(f, ti, si, f->t2s, NULL);
  if (f->cfg.reciprocal) {
    /* only sources some target chose can be reciprocal: match just those
     * (s2t stays -1 for the others) */
    int32_t *need = f->mark;
    for (int s = 0; s < cs->n; s++)
      need[s] = -1;
    for (int t = 0; t < ct->n; t++)
      if (f->t2s[t] >= 0)
        need[f->t2s[t]] = 1;
    if (f->cfg.brute_force)
      match(f, si, ti, f->s2t, need);
    else
      match_tiled(f, si, ti, f->s2t, need);
  }
  float inv_dt = (float)(1.0 / st->dt);
  for (int t = 0; t < ct->n; t++) {
    int s = f->t2s[t];
    f->speed[t] = -1.0f;
    if (s < 0 || (f->cfg.reciprocal && f->s2t[s] != t))
      continue;
    float vx = (ct->pts[t].x - cs->pts[s].x) * inv_dt;
    float vy = (ct->pts[t].y - cs->pts[s].y) * inv_dt;
    float vz = (ct->pts[t].z - cs->pts[s].z) * inv_dt;
    f->speed[t] = sqrtf(vx * vx + vy * vy + vz * vz);
    st->n_recip++;
  }
  int n = 0;
  for (int t = 0; t < ct->n; t++) {
    if (f->speed[t] < 0.0f)
      continue;
    if (f->cfg.reject_slow && !(f->speed[t] > f->cfg.min_speed)) {
      st->n_slow++;
      continue;
    }
    float q[3] = {ct->pts[t].x, ct->pts[t].y, ct->pts[t].z};
    if (f->cfg.reject_isolated && isolated(f, t, q)) {
      st->n_isolated++;
      continue;
    }
    if (n >= out_cap)
      return MM_EFULL;
    int s = f->t2s[t];
    mm_flow_vec_t *o = &out[n++];
    o->p[0] = q[0];
    o->p[1] = q[1];
    o->p[2] = q[2];
    o->v[0] = (q[0] - cs->pts[s].x) * inv_dt;
    o->v[1] = (q[1] - cs->pts[s].y) * inv_dt;
    o->v[2] = (q[2] - cs->pts[s].z) * inv_dt;
    o->src = s;
    o->tgt = t;
  }
  st->n_out = n;
  return n;
}

int mm_flow_push(mm_flow_t *f, const mm_cloud_t *c, mm_flow_vec_t *out, int out_cap)
{
  if (!f || !c || (c->n > 0 && !c->pts) || c->n < 0 || (out_cap > 0 && !out) || out_cap < 0)
    return MM_EINVAL;
  if (c->n > f->cap)
    return MM_EFULL;
  if (f->have && c->utime <= f->cl[f->cur].utime)
    return MM_ERANGE;
  int slot = f->have ? f->cur ^ 1 : f->cur;
  mm_cloud_t *dst = &f->cl[slot];
  int rc;
  if (f->cfg.leaf > 0.0f) {
    rc = mm_voxel_filter(&f->vox, c, dst);
    if (rc < 0)
      return rc;
  } else {
    int m = 0;
    for (int i = 0; i < c->n; i++)
      if (isfinite(c->pts[i].x) && isfinite(c->pts[i].y) && isfinite(c->pts[i].z))
        dst->pts[m++] = c->pts[i];
    dst->n = m;
    dst->utime = c->utime;
  }
  /* points beyond MM_FLOW_MAX_COORD are dropped like non-finite ones: the
   * tiled search pads candidate lists with sentinels far beyond it */
  int m = 0;
  for (int i = 0; i < dst->n; i++)
    if (fabsf(dst->pts[i].x) <= MM_FLOW_MAX_COORD && fabsf(dst->pts[i].y) <= MM_FLOW_MAX_COORD &&
        fabsf(dst->pts[i].z) <= MM_FLOW_MAX_COORD)
      dst->pts[m++] = dst->pts[i];
  dst->n = m;
  for (int i = 0; i < dst->n; i++)
    mm_flow_hsv_cone(dst->pts[i].r, dst->pts[i].g, dst->pts[i].b, &f->hsv[slot][3 * i]);
  if (!f->cfg.brute_force) {
    rc = mm_kd_build(&f->tree[slot], dst->pts, dst->n);
    if (rc)
      return rc;
    /* colours in tree order: a tile's gather copies them beside the coordinates */
    const int32_t *perm = f->tree[slot].perm;
    for (int i = 0; i < dst->n; i++)
      for (int d = 0; d < 3; d++)
        f->th[slot][d][i] = f->hsv[slot][3 * perm[i] + d];
  }
  f->cur = slot;
  if (!f->have) {
    f->have = 1;
    return 0;
  }
  return compute(f, out, out_cap);
}

int mm_flow_compute(mm_flow_t *f, const mm_cloud_t *src, const mm_cloud_t *tgt,
                    mm_flow_vec_t *out, int out_cap)
{
  if (!f)
    return MM_EINVAL;
  mm_flow_reset(f);
  int rc = mm_flow_push(f, src, NULL, 0);
  if (rc < 0)
    return rc;
  return mm_flow_push(f, tgt, out, out_cap);
}
