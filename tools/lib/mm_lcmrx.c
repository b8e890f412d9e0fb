#include "mm_lcmrx.h"

#include <stdint.h>
#include "mm_error.h"
#include "mm_lcmconv.h"

static int64_t be64(const uint8_t *p)
{
  uint64_t v = 0;
  for (int i = 0; i < 8; i++) v = (v << 8) | p[i];
  return (int64_t)v;
}

mm_reject_t mm_lcmrx_skeleton(const void *buf, size_t len, mimic_skeleton_t *msg, mm_skeleton_t *out)
{
  if (len < 8 || len > (size_t)INT32_MAX) return MM_REJ_DECODE;
  if (be64(buf) != __mimic_skeleton_t_get_hash()) return MM_REJ_HASH;
  int n = mimic_skeleton_t_decode(buf, 0, (int)len, msg);
  if (n < 0 || (size_t)n != len) return MM_REJ_DECODE;
  mm_skel_from_lcm(msg, out);
  return MM_REJ_NONE;
}

int mm_lcmrx_control(const void *buf, size_t len, mimic_control_t *msg)
{
  if (len < 8 || len > (size_t)INT32_MAX) return MM_EPARSE;
  if (be64(buf) != __mimic_control_t_get_hash()) return MM_EFORMAT;
  int n = mimic_control_t_decode(buf, 0, (int)len, msg);
  if (n < 0 || (size_t)n != len || msg->arg_len < 0 || msg->arg_len > 256) return MM_EPARSE;
  return 0;
}

int mm_lcmrx_cloud(const void *buf, size_t len, mimic_point_cloud_t *msg, mm_cloud_point_t *pts, int cap, int *n)
{
  *n = 0;
  if (len < 8 || len > (size_t)INT32_MAX) return MM_EPARSE;
  if (be64(buf) != __mimic_point_cloud_t_get_hash()) return MM_EFORMAT;
  /* The frame name is the one variable-length field. LCM's decoder mallocs
   * whatever length the wire says (up to 2 GB) before checking that the
   * bytes are there, leaks it when a later field is short, and never checks
   * the terminating NUL: so the name is checked here first (1..256 bytes,
   * present, NUL-terminated), and a failed decode is cleaned up. */
  const uint8_t *b = buf;
  const size_t name_at = 8 + 8 + 8 + 4; /* hash, utime, seq, person_id */
  if (len < name_at + 4) return MM_EPARSE;
  uint32_t sl = ((uint32_t)b[name_at] << 24) | ((uint32_t)b[name_at + 1] << 16) | ((uint32_t)b[name_at + 2] << 8) |
                b[name_at + 3];
  if (sl < 1 || sl > 256 || name_at + 4 + sl > len || b[name_at + 4 + sl - 1] != 0) return MM_EPARSE;
  msg->frame = NULL;
  int used = mimic_point_cloud_t_decode(buf, 0, (int)len, msg);
  if (used < 0) {
    mimic_point_cloud_t_decode_cleanup(msg);
    return MM_EPARSE;
  }
  int k = msg->num_points, rc = 0;
  if ((size_t)used != len) rc = MM_EPARSE;
  else if (k < 0 || k > MIMIC_POINT_CLOUD_T_MAX_POINTS || k > cap) rc = MM_ERANGE;
  for (int i = 0; !rc && i < k; i++) {
    mm_cloud_point_t *p = &pts[i];
    p->x = msg->xyz[i][0], p->y = msg->xyz[i][1], p->z = msg->xyz[i][2];
    uint32_t c = (uint32_t)msg->rgb[i];
    p->r = (uint8_t)(c >> 16), p->g = (uint8_t)(c >> 8), p->b = (uint8_t)c, p->a = 255;
  }
  if (!rc) *n = k;
  mimic_point_cloud_t_decode_cleanup(msg);
  return rc;
}
