/* RGB-D recording sets (tools/lib/mm_rgbdrec.h): write and read back,
 * malformed lists and indexes named by file:line, the SUMFLOW sequence
 * descriptor (sampled and pooled), the per-frame SUMFLOW cache. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "mm_error.h"
#include "mm_rgbdrec.h"
#include "mm_testsup.h"

/* A textured slab (0.4 x 0.8 m, 1 cm grid, colour ramps along x and y). */
static int slab(mm_cloud_point_t *p, float dx)
{
  int n = 0;
  for (int i = 0; i < 40; i++)
    for (int j = 0; j < 80; j++) {
      p[n].x = -0.2f + 0.01f * (float)i + dx;
      p[n].y = 0.01f * (float)j;
      p[n].z = 2.5f;
      p[n].r = (uint8_t)(i * 6), p[n].g = (uint8_t)(j * 3), p[n].b = 128, p[n].a = 255;
      n++;
    }
  return n;
}

static char dir[512];

static void make_set(int frames)
{
  assert_int_equal(mm_ts_tmpdir(dir, sizeof dir), 0);
  static mm_cloud_point_t pts[3200];
  char err[256];
  mm_rgbdrec_writer_t w;
  assert_int_equal(mm_rgbdrec_writer_open(&w, dir, "s01_e01", err, sizeof err), 0);
  for (int k = 0; k < frames; k++) {
    /* still for 3 frames, then 4 cm a frame to +x (1.2 m/s: faster than the
     * flow's 0.75 m/s isolated-mover bar) */
    int n = slab(pts, k < 3 ? 0.0f : 0.04f * (float)(k - 2));
    assert_int_equal(mm_rgbdrec_writer_frame(&w, (int64_t)k * 33333, pts, n, err, sizeof err), 0);
  }
  assert_int_equal(mm_rgbdrec_writer_close(&w, err, sizeof err), frames);
  mm_rgbdrec_set_t s;
  memset(&s, 0, sizeof s);
  mm_rgbdrec_t rec = {"s01_e01", 1, frames, NULL, NULL};
  mm_rgbdrec_seg_t seg = {1, "push", 0, 100000, (int64_t)(frames - 1) * 33333};
  s.n_rec = 1, s.rec = &rec, s.n_seg = 1, s.seg = &seg;
  const char *src[] = {"synthetic"};
  assert_int_equal(mm_rgbdrec_write_lists(dir, &s, src, err, sizeof err), 0);
}

static void rm_set(void)
{
  assert_int_equal(mm_ts_rmtree(dir), 0);
}

static void test_round_trip_and_cache(void **st)
{
  (void)st;
  make_set(8);
  char err[256] = "";
  mm_rgbdrec_set_t s;
  int rc = mm_rgbdrec_open(dir, &s, err, sizeof err);
  if (rc)
    fprintf(stderr, "%s\n", err);
  assert_int_equal(rc, 0);
  assert_int_equal(s.n_rec, 1);
  assert_int_equal(s.rec[0].n_frames, 8);
  assert_int_equal(s.rec[0].subject, 1);
  assert_true(s.rec[0].utime[7] == 7 * 33333);
  assert_int_equal(s.n_seg, 1);
  assert_string_equal(s.seg[0].action, "push");
  assert_true(s.seg[0].t0 == 100000);
  mm_cloud_point_t *p;
  int n;
  assert_int_equal(mm_rgbdrec_read(&s, 0, 5, &p, &n, err, sizeof err), 0);
  assert_int_equal(n, 3200);
  assert_true(fabsf(p[0].x - (-0.2f + 0.12f)) < 1e-6f);
  assert_int_equal(p[79].g, 237);
  free(p);
  /* SUMFLOW sums: nothing moves in frames 1, 2; then every cell's sum points to +x */
  float *raw;
  rc = mm_rgbdrec_sumflow(&s, 0, 1, &raw, err, sizeof err);
  assert_int_equal(rc, 0);
  for (int k = 0; k < 3; k++)
    for (int i = 0; i < MM_SUMFLOW_DIM; i++)
      assert_true(raw[k * MM_SUMFLOW_DIM + i] == 0.0f);
  for (int k = 4; k < 8; k++) {
    double sx = 0, syz = 0;
    for (int c = 0; c < 64; c++) {
      sx += raw[k * MM_SUMFLOW_DIM + 3 * c];
      syz += fabs(raw[k * MM_SUMFLOW_DIM + 3 * c + 1]) + fabs(raw[k * MM_SUMFLOW_DIM + 3 * c + 2]);
    }
    assert_true(sx > 300.0);      /* hundreds of points at ~1.2 m/s */
    assert_true(syz < 0.2 * sx);  /* and moving along x */
  }
  /* the second call reads the cache: same numbers; a damaged cache is rebuilt */
  float *raw2;
  assert_int_equal(mm_rgbdrec_sumflow(&s, 0, 1, &raw2, err, sizeof err), 0);
  assert_memory_equal(raw, raw2, 8 * MM_SUMFLOW_DIM * sizeof(float));
  free(raw2);
  char cp[600];
  snprintf(cp, sizeof cp, "%s/s01_e01/sumflow-r1.f32", dir);
  assert_int_equal(truncate(cp, 100), 0);
  assert_int_equal(mm_rgbdrec_sumflow(&s, 0, 1, &raw2, err, sizeof err), 0);
  assert_memory_equal(raw, raw2, 8 * MM_SUMFLOW_DIM * sizeof(float));
  free(raw2);
  free(raw);
  mm_rgbdrec_close(&s);
  rm_set();
}

static void test_descriptor(void **st)
{
  (void)st;
  enum { N = 31 };
  static float raw[N * MM_SUMFLOW_DIM];
  int64_t t[N];
  for (int k = 0; k < N; k++) {
    t[k] = (int64_t)k * 33333;
    if (k > 0) /* frame k moves along component k only; frame 0 has no flow */
      raw[k * MM_SUMFLOW_DIM + k] = 1.0f;
  }
  float out[5 * MM_SUMFLOW_DIM];
  /* sampled: each instant takes its nearest frame (frame 0 has no flow: frame 1) */
  assert_int_equal(mm_rgbdrec_descriptor(raw, t, N, 0, t[N - 1], 5, 0, out), 0);
  for (int q = 0; q < 5; q++) {
    int k;
    double tq = (double)t[N - 1] * q / 4;
    int best = 0;
    for (int j = 0; j < N; j++)
      if (fabs((double)t[j] - tq) < fabs((double)t[best] - tq))
        best = j;
    k = best == 0 ? 1 : best;
    assert_true(out[q * MM_SUMFLOW_DIM + k] == 1.0f);
  }
  /* pooled: every frame of each span once; the spans tile the segment */
  assert_int_equal(mm_rgbdrec_descriptor(raw, t, N, 0, t[N - 1], 5, 1, out), 0);
  int count = 0;
  for (int q = 0; q < 5; q++) {
    double ss = 0;
    for (int i = 0; i < MM_SUMFLOW_DIM; i++) {
      ss += out[q * MM_SUMFLOW_DIM + i] * out[q * MM_SUMFLOW_DIM + i];
      count += out[q * MM_SUMFLOW_DIM + i] > 0;
    }
    assert_true(fabs(ss - 1.0) < 1e-5);
  }
  assert_int_equal(count, N - 1); /* frames 1..30, each in exactly one span (frame 0 is zero) */
  /* F = 1 pooled: the whole span */
  assert_int_equal(mm_rgbdrec_descriptor(raw, t, N, t[10], t[19], 1, 1, out), 0);
  for (int i = 0; i < MM_SUMFLOW_DIM; i++)
    assert_true(fabsf(out[i] - (i >= 10 && i <= 19 ? 1.0f / sqrtf(10.0f) : 0.0f)) < 1e-6f);
  assert_int_equal(mm_rgbdrec_descriptor(raw, t, N, 10, 5, 1, 0, out), MM_EINVAL);
}

static void expect_error(const char *recs, const char *segs, const char *index, int want_rc, const char *want)
{
  FILE *fr = fmemopen((void *)recs, strlen(recs), "r");
  FILE *fs = fmemopen((void *)segs, strlen(segs), "r");
  mm_rgbdrec_set_t s;
  char err[256] = "";
  int rc = mm_rgbdrec_parse("SET", fr, fs, NULL, NULL, &s, err, sizeof err);
  (void)index;
  fclose(fr);
  fclose(fs);
  assert_int_equal(rc, want_rc);
  if (!strstr(err, want))
    fprintf(stderr, "got: %s\nwant: %s\n", err, want);
  assert_non_null(strstr(err, want));
}

static const char *g_index;
static void *open_mem(const void *user, const char *name)
{
  (void)user;
  (void)name;
  return fmemopen((void *)g_index, strlen(g_index), "r");
}

static void expect_index_error(const char *index, const char *want)
{
  const char *recs = MM_RGBDREC_MAGIC "\ns01_e01 1 3 src\n";
  FILE *fr = fmemopen((void *)recs, strlen(recs), "r");
  FILE *fs = fmemopen((void *)"", 0, "r");
  g_index = index;
  mm_rgbdrec_set_t s;
  char err[256] = "";
  int rc = mm_rgbdrec_parse("SET", fr, fs, open_mem, NULL, &s, err, sizeof err);
  fclose(fr);
  if (fs)
    fclose(fs);
  assert_int_equal(rc, MM_EPARSE);
  if (!strstr(err, want))
    fprintf(stderr, "got: %s\nwant: %s\n", err, want);
  assert_non_null(strstr(err, want));
}

static void test_malformed(void **st)
{
  (void)st;
  expect_error("# not it\n", "", "", MM_EFORMAT, "SET/recordings.txt:1: not a mimic RGB-D recording set");
  expect_error(MM_RGBDREC_MAGIC "\ns01 1 zero src\n", "", "", MM_EPARSE, "SET/recordings.txt:2: expected");
  expect_error(MM_RGBDREC_MAGIC "\n../x 1 3 src\n", "", "", MM_EPARSE, "SET/recordings.txt:2: expected");
  expect_index_error("0 0 10\n1 0 10\n2 66666 10\n", "SET/s01_e01/index.txt:2: negative point count or time");
  expect_index_error("0 0 10\n2 33333 10\n", "SET/s01_e01/index.txt:2: frame numbers must count");
  expect_index_error("# c\n0 0 10\n1 33333 10\n", "SET/s01_e01/index.txt:3: fewer frames");
  expect_index_error("0 0 10\n1 33333 10 x\n", "SET/s01_e01/index.txt:2: expected 'K UTIME_US POINTS'");
  expect_index_error("0 0 10\n1 1 1\n2 2 2\n3 3 3\n", "SET/s01_e01/index.txt:4: more frames");
}

int main(void)
{
  const struct CMUnitTest t[] = {
    cmocka_unit_test(test_round_trip_and_cache),
    cmocka_unit_test(test_descriptor),
    cmocka_unit_test(test_malformed),
  };
  return cmocka_run_group_tests(t, NULL, NULL);
}
