/* libFuzzer target: the RGB-D recording-set parser (recordings.txt,
 * segments.txt and every recording's index.txt) on arbitrary bytes: the
 * input is cut at the first two NUL bytes into the three texts (the index
 * text serves every recording). A successful parse must be consistent. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "mm_rgbdrec.h"

static const uint8_t *g_ix;
static size_t g_ixn;

static void *open_index(const void *user, const char *name)
{
  (void)user;
  (void)name;
  return g_ixn ? fmemopen((void *)g_ix, g_ixn, "r") : NULL;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  const uint8_t *z1 = memchr(data, 0, size);
  size_t n1 = z1 ? (size_t)(z1 - data) : size;
  const uint8_t *p2 = z1 ? z1 + 1 : data + size;
  size_t rest = size - (size_t)(p2 - data);
  const uint8_t *z2 = memchr(p2, 0, rest);
  size_t n2 = z2 ? (size_t)(z2 - p2) : rest;
  g_ix = z2 ? z2 + 1 : p2 + rest;
  g_ixn = size - (size_t)(g_ix - data);
  if (n1 == 0)
    return 0;
  FILE *fr = fmemopen((void *)data, n1, "r");
  FILE *fs = n2 ? fmemopen((void *)p2, n2, "r") : NULL;
  mm_rgbdrec_set_t s;
  char err[256];
  if (fr && mm_rgbdrec_parse("fuzz", fr, fs, open_index, NULL, &s, err, sizeof err) == 0) {
    for (int r = 0; r < s.n_rec; r++)
      for (int k = 1; k < s.rec[r].n_frames; k++)
        if (s.rec[r].utime[k] <= s.rec[r].utime[k - 1] || s.rec[r].points[k] < 0)
          abort();
    for (int i = 0; i < s.n_seg; i++)
      if (s.seg[i].rec < 0 || s.seg[i].rec >= s.n_rec || s.seg[i].t1 < s.seg[i].t0)
        abort();
    mm_rgbdrec_close(&s);
  }
  if (fr)
    fclose(fr);
  if (fs)
    fclose(fs);
  return 0;
}
