/* mm_flow: 3D motion flow between two coloured point clouds of a person
 * (thesis section 2.2, after Bhattacharya/Munaro et al. [7]).
 *
 * Pipeline per frame pair (source = earlier, target = later):
 *  0. voxel-grid filter both clouds (leaf 0.02 m);
 *  1. for every target point, its K (50) nearest source points in XYZ, and
 *     among them the nearest in HSV (eq. 2.1); likewise source -> target;
 *  2. keep reciprocal pairs only (t -> s and s -> t agree);
 *  3. v = (p_target - p_source) / (t_target - t_source), eq. 2.2, with the
 *     clouds' own utime stamps;
 *  4. drop points with |v| <= min_speed (0.3 m/s), then drop isolated movers:
 *     a moving point none of whose neighbours (other reciprocal target
 *     points within iso_radius) moves faster than iso_speed (0.75 m/s).
 * HSV distance: Euclidean in the HSV cone (V*S*cos H, V*S*sin H, V), which
 * keeps hue circular and makes it count less as a colour greys out (docs/
 * recognition.md). Every step can be switched off for ablations (fig. 2.6b).
 *
 * Contract: all memory is the caller's (mm_flow_work_size); after init no
 * call allocates. mm_flow_push filters a new cloud and, once two are held,
 * computes the flow from the previous one, so a stream filters each cloud
 * once. Index: a k-d tree per cloud; the K-nearest queries are answered per
 * tile (the queries of one leaf share one radius gather, bounded by the
 * triangle inequality; mm_flow.c), exactly: brute_force = true uses
 * exhaustive search instead, the reference, and the matches are identical
 * (same (d2, index) order, see mm_kdtree.h; tested element by element).
 * Errors: MM_EINVAL, MM_EFULL (capacity), MM_ERANGE (non-increasing time). */
#ifndef MM_FLOW_H
#define MM_FLOW_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include "mm_kdtree.h"
#include "mm_voxel.h"

#define MM_FLOW_MAX_K 128
#define MM_FLOW_MAX_COORD 1e6f /* m: farther points are dropped (the search's sentinels lie at 1e18) */
#define MM_FLOW_CHUNK 8      /* candidate distances per vectorised step */
#define MM_FLOW_BINS 32      /* d2 histogram bins of the K-th selection */
#define MM_FLOW_SHELLS 32    /* distance shells of a tile's candidates */

typedef struct {
  float leaf;         /* voxel size, m (0.02); <= 0 disables the filter */
  int k;              /* K nearest in XYZ (50) */
  float min_speed;    /* m/s (0.3) */
  float iso_speed;    /* m/s (0.75) */
  float iso_radius;   /* m (0.05): neighbourhood of the isolation test */
  bool reciprocal, reject_slow, reject_isolated;
  bool brute_force;   /* exhaustive search: the reference */
} mm_flow_cfg_t;

typedef struct {
  float p[3];         /* target point (after filtering) */
  float v[3];         /* velocity, m/s */
  int32_t src, tgt;   /* indices into the filtered source / target clouds */
} mm_flow_vec_t;

typedef struct {
  int n_src, n_tgt;       /* points after filtering */
  int n_recip;            /* reciprocal pairs (or all t->s when reciprocal is off) */
  int n_slow, n_isolated; /* rejected by step 4 */
  int n_out;              /* surviving flow vectors */
  double dt;              /* s */
} mm_flow_stats_t;

typedef struct {
  mm_flow_cfg_t cfg;
  int cap;
  mm_voxel_t vox;
  mm_cloud_t cl[2];       /* filtered clouds; cur is the newest */
  float *hsv[2];          /* 3 floats per point */
  mm_kdtree_t tree[2];
  int cur, have;
  int32_t *t2s, *s2t;     /* matches (-1 = none); t2s indexes the target; s2t is
                             computed only for sources some target matched */
  float *speed;           /* per target point, -1 when not matched */
  int32_t *mark;          /* per source point: chosen by some target */
  float *cx, *cy, *cz;    /* a tile's candidates (structure of arrays, padded) */
  int32_t *cidx;
  float *ch[3];           /* their HSV cone colours */
  int32_t *gslot;         /* the same as gathered (tree slots), before the shell sort */
  float *th[2][3];        /* each cloud's HSV cone colours in its tree's order */
  float *cd;              /* a query's lanes (the tile's candidates it scans): d2 ... */
  float *sh;              /* ... HSV distances ... */
  int32_t *sbin;          /* ... and d2 histogram bins */
  uint8_t *sb8;           /* the bins again as bytes (padded), for the counts */
  uint8_t *sb;            /* the gathered candidates' distance shells */
  uint64_t *kring;        /* the (d2, idx) keys of the bin holding the K-th */
  mm_flow_stats_t stats;
} mm_flow_t;

void mm_flow_defaults(mm_flow_cfg_t *cfg);
/* Work bytes for raw input clouds of up to cap points. */
size_t mm_flow_work_size(const mm_flow_cfg_t *cfg, int cap);
int mm_flow_init(mm_flow_t *f, const mm_flow_cfg_t *cfg, int cap, void *work, size_t work_len);
void mm_flow_reset(mm_flow_t *f);
/* Filters c and computes the flow from the previously pushed cloud (if any)
 * into out (up to out_cap vectors). Returns the vector count (0 for the
 * first cloud) or MM_E*. */
int mm_flow_push(mm_flow_t *f, const mm_cloud_t *c, mm_flow_vec_t *out, int out_cap);
/* Reset + push(src) + push(tgt). */
int mm_flow_compute(mm_flow_t *f, const mm_cloud_t *src, const mm_cloud_t *tgt,
                    mm_flow_vec_t *out, int out_cap);
/* The filtered cloud of the last push (the target of the last flow) and the one before. */
const mm_cloud_t *mm_flow_target(const mm_flow_t *f);
const mm_cloud_t *mm_flow_source(const mm_flow_t *f);
/* HSV cone coordinates of an RGB colour (0..255). */
void mm_flow_hsv_cone(uint8_t r, uint8_t g, uint8_t b, float out[3]);

#endif
