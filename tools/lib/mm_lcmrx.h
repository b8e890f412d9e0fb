/* mm_lcmrx: the checks mimicd makes on a raw LCM payload before trusting it,
 * as pure functions of the bytes (so the libFuzzer target runs exactly the
 * daemon's code). The 8-byte type hash is compared first, so a message of
 * another type is told apart from a damaged one; the generated decoder must
 * then consume exactly the bytes received. Fixed-size types only: nothing
 * here allocates, but for point_cloud_t's frame name (a string LCM's decoder
 * allocates and mm_lcmrx_cloud frees before returning). */
#ifndef MM_LCMRX_H
#define MM_LCMRX_H

#include <stddef.h>
#include "mimic_control_t.h"
#include "mimic_point_cloud_t.h"
#include "mimic_skeleton_t.h"
#include "mm_skeleton.h"
#include "mm_voxel.h"

/* MM_REJ_NONE with *msg decoded and *out filled, MM_REJ_HASH (too short
 * for a hash counts as MM_REJ_DECODE) or MM_REJ_DECODE. */
mm_reject_t mm_lcmrx_skeleton(const void *buf, size_t len, mimic_skeleton_t *msg, mm_skeleton_t *out);

/* 0, MM_EFORMAT (wrong type hash) or MM_EPARSE (undecodable, trailing
 * bytes, arg_len outside 0..256). */
int mm_lcmrx_control(const void *buf, size_t len, mimic_control_t *msg);

/* A point_cloud_t payload into pts (cap points): 0 with *n set, MM_EFORMAT
 * (wrong type hash), MM_EPARSE (undecodable, trailing bytes), MM_ERANGE
 * (num_points outside 0..MAX_POINTS or above cap). msg is large (320 KB):
 * give it static storage; its string is freed by
 * mimic_point_cloud_t_decode_cleanup() (called here). */
int mm_lcmrx_cloud(const void *buf, size_t len, mimic_point_cloud_t *msg, mm_cloud_point_t *pts, int cap, int *n);

#endif
