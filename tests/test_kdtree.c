/* k-d tree: K nearest and radius queries equal an exhaustive search's, on
 * random clouds and on a lattice full of distance ties. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include "mm_error.h"
#include "mm_kdtree.h"
#include "mm_rand.h"

typedef struct {
  mm_kdtree_t t;
  void *work;
  mm_cloud_point_t *pts;
} fix_t;

static void fix_init(fix_t *f, int cap)
{
  size_t w = mm_kd_work_size(cap);
  f->work = malloc(w);
  f->pts = calloc((size_t)cap, sizeof(*f->pts));
  assert_int_equal(mm_kd_init(&f->t, cap, f->work, w), 0);
}

static void fix_free(fix_t *f)
{
  free(f->work);
  free(f->pts);
}

static void check_queries(fix_t *f, int n, mm_rand_t *r, int nq, int k)
{
  mm_kd_hit_t a[64], b[64];
  for (int q = 0; q < nq; q++) {
    float p[3];
    if (q % 2) { /* query at a cloud point: distance-0 hits and ties */
      const mm_cloud_point_t *c = &f->pts[mm_rand_below(r, (uint64_t)n)];
      p[0] = c->x, p[1] = c->y, p[2] = c->z;
    } else {
      p[0] = (float)mm_rand_uniform(r) * 1.2f - 0.1f;
      p[1] = (float)mm_rand_uniform(r) * 1.2f - 0.1f;
      p[2] = (float)mm_rand_uniform(r) * 1.2f - 0.1f;
    }
    int na = mm_kd_knn(&f->t, p, k, a);
    int nb = mm_kd_knn_brute(f->pts, n, p, k, b);
    mm_kd_hit_t c[64];
    int nc = mm_kd_knn_set(&f->t, p, k, c);
    assert_int_equal(nc, nb);
    /* bounded: at the exact K-th distance the same set, just under it fewer */
    mm_kd_hit_t w[64];
    int nw = mm_kd_knn_within(&f->t, p, k, b[nb - 1].d2, w);
    assert_int_equal(nw, nb);
    for (int i = 0; i < nw; i++) {
      int seen = 0;
      for (int j = 0; j < nb; j++)
        seen += w[i].idx == b[j].idx;
      assert_int_equal(seen, 1);
    }
    if (nb == k && b[nb - 1].d2 > 0.0f)
      assert_true(mm_kd_knn_within(&f->t, p, k, b[nb - 1].d2 * 0.999f, w) < k);
    for (int i = 0; i < nc; i++) { /* same set, any order */
      int seen = 0;
      for (int j = 0; j < nb; j++)
        seen += c[i].idx == b[j].idx;
      assert_int_equal(seen, 1);
    }
    assert_int_equal(na, nb);
    assert_int_equal(na, k < n ? k : n);
    /* the K-th distance alone: exactly the brute force's last, unbounded or
     * bounded at it; just under it too few points qualify */
    if (nb == k) {
      assert_true(mm_kd_kth_d2(&f->t, p, k, INFINITY) == b[nb - 1].d2);
      assert_true(mm_kd_kth_d2(&f->t, p, k, b[nb - 1].d2) == b[nb - 1].d2);
      if (b[nb - 1].d2 > 0.0f)
        assert_true(mm_kd_kth_d2(&f->t, p, k, b[nb - 1].d2 * 0.999f) == -1.0f);
    }
    for (int i = 0; i < na; i++) {
      assert_int_equal(a[i].idx, b[i].idx);
      assert_true(a[i].d2 == b[i].d2);
      if (i)
        assert_true(a[i - 1].d2 <= a[i].d2);
    }
    /* radius: same set as a scan */
    float r2 = 0.01f;
    mm_kd_hit_t h[1024];
    int nr = mm_kd_radius(&f->t, p, r2, h, 1024);
    int cnt = 0;
    for (int i = 0; i < n; i++) {
      float c[3] = {f->pts[i].x, f->pts[i].y, f->pts[i].z};
      if (mm_kd_d2(c, p) <= r2)
        cnt++;
    }
    assert_int_equal(nr, cnt);
    for (int i = 0; i < nr && i < 1024; i++) {
      const mm_cloud_point_t *c = &f->pts[h[i].idx];
      float cc[3] = {c->x, c->y, c->z};
      assert_true(mm_kd_d2(cc, p) <= r2);
    }
    /* gather: the same set, with the stored coordinates and distances */
    static float gx[1024], gy[1024], gz[1024], gd[1024];
    static int32_t gi[1024];
    int ng = mm_kd_gather(&f->t, p, r2, gx, gy, gz, gi, gd, 1024);
    assert_int_equal(ng, cnt);
    for (int i = 0; i < ng && i < 1024; i++) {
      const mm_cloud_point_t *c = &f->pts[gi[i]];
      float cc[3] = {c->x, c->y, c->z};
      assert_true(gx[i] == c->x && gy[i] == c->y && gz[i] == c->z);
      assert_true(gd[i] == mm_kd_d2(cc, p) && gd[i] <= r2);
      for (int j = 0; j < i; j++)
        assert_true(gi[j] != gi[i]);
    }
    /* gather with shells: the same set as tree slots, each with its shell,
     * the counts per shell; with a small cap only cap written and counted */
    static int32_t gs[1024];
    static uint8_t gsh[1024];
    int count[8], csum = 0;
    int ns = mm_kd_gather_shells(&f->t, p, r2, 8, gs, gsh, count, 1024);
    assert_int_equal(ns, cnt);
    for (int i = 0; i < 8; i++)
      csum += count[i];
    assert_int_equal(csum, ns < 1024 ? ns : 1024);
    for (int i = 0; i < ns && i < 1024; i++) {
      const int sl = gs[i];
      const float cc[3] = {f->t.xyz[sl], f->t.xyz[f->t.stride + sl], f->t.xyz[2 * f->t.stride + sl]};
      const mm_cloud_point_t *c = &f->pts[f->t.perm[sl]];
      assert_true(cc[0] == c->x && cc[1] == c->y && cc[2] == c->z);
      const float d2 = mm_kd_d2(cc, p);
      assert_true(d2 <= r2);
      int want = (int)(d2 * (8.0f / r2));
      assert_int_equal(gsh[i], want < 7 ? want : 7);
      for (int j = 0; j < i; j++)
        assert_true(gs[j] != gs[i]);
    }
    if (ns > 2) {
      int cnt2[8], c2 = 0;
      assert_int_equal(mm_kd_gather_shells(&f->t, p, r2, 8, gs, gsh, cnt2, 2), ns);
      for (int i = 0; i < 8; i++)
        c2 += cnt2[i];
      assert_int_equal(c2, 2);
    }
  }
}

static void test_random_matches_brute(void **st)
{
  (void)st;
  fix_t f;
  const int n = 5000;
  fix_init(&f, n);
  mm_rand_t r;
  mm_rand_seed(&r, 7);
  for (int i = 0; i < n; i++) {
    f.pts[i].x = (float)mm_rand_uniform(&r);
    f.pts[i].y = (float)mm_rand_uniform(&r);
    f.pts[i].z = (float)mm_rand_uniform(&r) * 0.1f; /* flattish, like a body surface */
  }
  assert_int_equal(mm_kd_build(&f.t, f.pts, n), 0);
  check_queries(&f, n, &r, 400, 50);
  check_queries(&f, n, &r, 100, 1);
  check_queries(&f, n, &r, 50, 64); /* the buffer's selections run more often */
  fix_free(&f);
}

static void test_lattice_ties(void **st)
{
  (void)st;
  fix_t f;
  const int s = 14, n = s * s * s;
  fix_init(&f, n);
  int i = 0;
  /* scrambled order so that index tie-breaking is really exercised */
  for (int a = 0; a < n; a++) {
    int b = (a * 1237) % n;
    f.pts[i].x = 0.05f * (float)(b % s);
    f.pts[i].y = 0.05f * (float)((b / s) % s);
    f.pts[i].z = 0.05f * (float)(b / (s * s));
    i++;
  }
  assert_int_equal(mm_kd_build(&f.t, f.pts, n), 0);
  mm_rand_t r;
  mm_rand_seed(&r, 3);
  check_queries(&f, n, &r, 300, 50);
  fix_free(&f);
}

static void test_small_and_errors(void **st)
{
  (void)st;
  fix_t f;
  fix_init(&f, 4);
  mm_kd_hit_t h[8];
  float q[3] = {0, 0, 0};
  assert_int_equal(mm_kd_build(&f.t, f.pts, 0), 0);
  assert_int_equal(mm_kd_knn(&f.t, q, 3, h), 0);
  assert_int_equal(mm_kd_build(&f.t, f.pts, 5), MM_EFULL);
  for (int i = 0; i < 4; i++)
    f.pts[i].x = (float)i; /* also: all-equal y/z */
  assert_int_equal(mm_kd_build(&f.t, f.pts, 4), 0);
  assert_int_equal(mm_kd_knn(&f.t, q, 8, h), 4);
  assert_int_equal(h[0].idx, 0);
  assert_int_equal(h[3].idx, 3);
  assert_int_equal(mm_kd_knn(&f.t, q, 0, h), MM_EINVAL);
  /* 100 coincident points: one leaf larger than MM_KD_LEAF */
  fix_t g;
  fix_init(&g, 100);
  for (int i = 0; i < 100; i++)
    g.pts[i].x = 0.5f, g.pts[i].y = 0.25f, g.pts[i].z = 1.0f;
  assert_int_equal(mm_kd_build(&g.t, g.pts, 100), 0);
  mm_kd_hit_t hh[64];
  assert_int_equal(mm_kd_knn(&g.t, q, 50, hh), 50);
  for (int i = 0; i < 50; i++)
    assert_int_equal(hh[i].idx, i); /* ties: lowest indices, ascending */
  const float c0[3] = {0.5f, 0.25f, 1.0f};
  assert_true(mm_kd_kth_d2(&g.t, q, 50, INFINITY) == hh[49].d2);
  assert_true(mm_kd_kth_d2(&g.t, c0, 100, INFINITY) == 0.0f);
  assert_true(mm_kd_kth_d2(&g.t, c0, 101, INFINITY) == -1.0f); /* more than n */
  assert_true(mm_kd_kth_d2(&g.t, c0, 0, INFINITY) == -1.0f);
  assert_true(mm_kd_kth_d2(&g.t, c0, MM_KD_KTH_MAX + 1, INFINITY) == -1.0f);
  fix_free(&g);
  int cnt[4];
  int32_t sl[4];
  uint8_t shl[4];
  assert_int_equal(mm_kd_gather_shells(&f.t, q, 0.0f, 4, sl, shl, cnt, 4), MM_EINVAL);
  assert_int_equal(mm_kd_gather_shells(&f.t, q, 1.0f, 0, sl, shl, cnt, 4), MM_EINVAL);
  assert_int_equal(mm_kd_gather_shells(&f.t, q, 1.0f, 4, sl, shl, cnt, 4), 2); /* x = 0 and 1 */
  char small[16];
  assert_int_equal(mm_kd_init(&f.t, 4, small, sizeof small), MM_EFULL);
  fix_free(&f);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_random_matches_brute),
    cmocka_unit_test(test_lattice_ties),
    cmocka_unit_test(test_small_and_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
