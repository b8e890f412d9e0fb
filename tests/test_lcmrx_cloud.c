/* mm_lcmrx_cloud: point_cloud_t payloads as mimic recognize receives them.
 * A clean message round-trips every point; a wrong hash, trailing bytes and
 * bad counts are refused; and the cases libFuzzer found in LCM's generated
 * decoder: a message cut after the frame name (the decoder leaked the name:
 * fuzz_lcm_cloud's first finding, tests/data/seeds/fuzz_lcm_cloud/), a name
 * length far beyond the message (the decoder would malloc it first) and a
 * name without its NUL. Leaks show under the ASan pass. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <stdint.h>
#include <string.h>
#include "mm_error.h"
#include "mm_lcmrx.h"

static mimic_point_cloud_t in, out;
static mm_cloud_point_t pts[MIMIC_POINT_CLOUD_T_MAX_POINTS];
static uint8_t buf[MIMIC_POINT_CLOUD_T_MAX_POINTS * 16 + 1024];

static int encode(int np)
{
  memset(&in, 0, sizeof in);
  in.utime = 1234567;
  in.seq = 42;
  in.frame = (char *)"camera";
  in.num_points = np;
  for (int i = 0; i < np; i++) {
    in.xyz[i][0] = 0.01f * (float)i, in.xyz[i][1] = -1.0f, in.xyz[i][2] = 2.5f;
    in.rgb[i] = 0x00102000 | (i & 0xff);
  }
  int len = mimic_point_cloud_t_encode(buf, 0, (int)sizeof buf, &in);
  assert_true(len > 0);
  return len;
}

static void put32(size_t off, uint32_t v)
{
  for (int i = 0; i < 4; i++)
    buf[off + (size_t)i] = (uint8_t)(v >> (24 - 8 * i));
}

static void test_round_trip(void **st)
{
  (void)st;
  int len = encode(300), n = -1;
  assert_int_equal(mm_lcmrx_cloud(buf, (size_t)len, &out, pts, MIMIC_POINT_CLOUD_T_MAX_POINTS, &n), 0);
  assert_int_equal(n, 300);
  assert_true(out.utime == 1234567 && out.seq == 42);
  assert_true(pts[299].x == 0.01f * 299.0f && pts[299].z == 2.5f);
  assert_int_equal(pts[299].r, 0x10);
  assert_int_equal(pts[299].g, 0x20);
  assert_int_equal(pts[299].b, 299 & 0xff);
  assert_int_equal(pts[299].a, 255);
  /* a cap below the count is a range error, not an overflow */
  assert_int_equal(mm_lcmrx_cloud(buf, (size_t)len, &out, pts, 299, &n), MM_ERANGE);
  assert_int_equal(n, 0);
}

static void test_refused(void **st)
{
  (void)st;
  int n;
  int len = encode(3);
  buf[0] ^= 1; /* hash */
  assert_int_equal(mm_lcmrx_cloud(buf, (size_t)len, &out, pts, 10, &n), MM_EFORMAT);
  len = encode(3);
  assert_int_equal(mm_lcmrx_cloud(buf, (size_t)len + 1, &out, pts, 10, &n), MM_EPARSE); /* trailing byte */
  const size_t count_at = 8 + 8 + 8 + 4 + 4 + 7; /* after "camera\0" */
  put32(count_at, (uint32_t)-1);
  assert_int_equal(mm_lcmrx_cloud(buf, (size_t)len, &out, pts, 10, &n), MM_ERANGE);
  put32(count_at, MIMIC_POINT_CLOUD_T_MAX_POINTS + 1);
  assert_int_equal(mm_lcmrx_cloud(buf, (size_t)len, &out, pts, MIMIC_POINT_CLOUD_T_MAX_POINTS, &n), MM_ERANGE);
  assert_int_equal(mm_lcmrx_cloud(buf, 5, &out, pts, 10, &n), MM_EPARSE);
}

static void test_fuzz_findings(void **st)
{
  (void)st;
  int n;
  /* cut right after the name: LCM's decoder allocated the name, then failed */
  int len = encode(3);
  (void)len;
  assert_int_equal(mm_lcmrx_cloud(buf, 8 + 8 + 8 + 4 + 4 + 7 + 2, &out, pts, 10, &n), MM_EPARSE);
  /* a name length of 2 GB: refused before any decoder allocates it */
  len = encode(3);
  put32(8 + 8 + 8 + 4, 0x7fffffffu);
  assert_int_equal(mm_lcmrx_cloud(buf, (size_t)len, &out, pts, 10, &n), MM_EPARSE);
  /* a name without its NUL */
  len = encode(3);
  buf[8 + 8 + 8 + 4 + 4 + 6] = 'X';
  assert_int_equal(mm_lcmrx_cloud(buf, (size_t)len, &out, pts, 10, &n), MM_EPARSE);
}

int main(void)
{
  const struct CMUnitTest t[] = {
    cmocka_unit_test(test_round_trip),
    cmocka_unit_test(test_refused),
    cmocka_unit_test(test_fuzz_findings),
  };
  return cmocka_run_group_tests(t, NULL, NULL);
}
