/* libFuzzer target: point_cloud_t payloads as mimic recognize receives them
 * (mm_lcmrx_cloud). First byte bit 0 clear: the rest is the payload (with
 * bit 1 the real type hash is written over its first 8 bytes). Bit 0 set:
 * a valid message is built from the input (times, a frame name, up to 64
 * points), encoded (320 KB: fixed capacity), optionally cut short or given a
 * bad count, and decoded; a clean decode must give back every point. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "mm_lcmrx.h"

static mimic_point_cloud_t in, out;
static mm_cloud_point_t pts[MIMIC_POINT_CLOUD_T_MAX_POINTS];
static uint8_t buf[MIMIC_POINT_CLOUD_T_MAX_POINTS * 16 + 4096];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  if (size < 1) return 0;
  uint8_t sel = data[0];
  int n = 0;
  if (!(sel & 1)) {
    size_t len = size - 1 > sizeof buf ? sizeof buf : size - 1;
    memcpy(buf, data + 1, len);
    if ((sel & 2) && len >= 8) {
      uint64_t h = (uint64_t)__mimic_point_cloud_t_get_hash();
      for (int i = 0; i < 8; i++) buf[i] = (uint8_t)(h >> (56 - 8 * i));
    }
    if (mm_lcmrx_cloud(buf, len, &out, pts, MIMIC_POINT_CLOUD_T_MAX_POINTS, &n) == 0 &&
        (n < 0 || n > MIMIC_POINT_CLOUD_T_MAX_POINTS))
      abort();
    return 0;
  }
  if (size < 2) return 0;
  char name[17] = {0};
  size_t nl = data[1] & 15;
  if (2 + nl > size) nl = size - 2;
  memcpy(name, data + 2, nl);
  for (size_t i = 0; i < nl; i++)
    if (!name[i]) name[i] = 'x';
  const uint8_t *p = data + 2 + nl;
  size_t rest = size - 2 - nl;
  int np = (int)(rest / 16 > 64 ? 64 : rest / 16);
  memset(&in, 0, sizeof in);
  in.utime = (int64_t)size;
  in.seq = sel;
  in.frame = name;
  in.num_points = np;
  for (int i = 0; i < np; i++) {
    memcpy(in.xyz[i], p + 16 * i, 12);
    memcpy(&in.rgb[i], p + 16 * i + 12, 4);
  }
  int len = mimic_point_cloud_t_encode(buf, 0, (int)sizeof buf, &in);
  if (len < 0) abort();
  if (sel & 2) len = len > 9 ? len - 1 - (int)(sel >> 4) : len; /* cut short: must fail */
  int bad_count = (sel & 4) != 0;
  if (bad_count) { /* num_points sits after utime, seq, person_id and the frame string */
    size_t off = 8 + 8 + 8 + 4 + 4 + nl + 1;
    int32_t v = (sel & 8) ? -1 : MIMIC_POINT_CLOUD_T_MAX_POINTS + 1;
    for (int i = 0; i < 4; i++) buf[off + (size_t)i] = (uint8_t)((uint32_t)v >> (24 - 8 * i));
  }
  int rc = mm_lcmrx_cloud(buf, (size_t)len, &out, pts, MIMIC_POINT_CLOUD_T_MAX_POINTS, &n);
  if (!(sel & 2) && !bad_count) {
    if (rc != 0 || n != np) abort();
    for (int i = 0; i < np; i++) {
      uint32_t c = (uint32_t)in.rgb[i];
      if (memcmp(&pts[i].x, &in.xyz[i][0], 4) || memcmp(&pts[i].y, &in.xyz[i][1], 4) ||
          memcmp(&pts[i].z, &in.xyz[i][2], 4) || pts[i].r != (uint8_t)(c >> 16) || pts[i].g != (uint8_t)(c >> 8) ||
          pts[i].b != (uint8_t)c)
        abort();
    }
  } else if (rc == 0 && (sel & 2) && len > 9) {
    abort(); /* a truncated message decoded */
  } else if (rc == 0 && bad_count) {
    abort();
  }
  return 0;
}
