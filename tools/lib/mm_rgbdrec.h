/* mm_rgbdrec: RGB-D recordings of people on disk, as `mimic render-rgbd`
 * writes them and the flow pipeline reads them (recognize-eval --descriptor
 * sumflow, recognize --descriptor sumflow, replay --clouds): recordings, not
 * renderer internals.
 *
 * A recording set is a directory:
 *   DIR/recordings.txt  "# mimic rgbd v1", then "NAME SUBJECT FRAMES SOURCE" per recording
 *   DIR/segments.txt    "SUBJECT ACTION NAME T0_US T1_US" per labelled segment
 *                       (times on the recording's clock, 0 = its first frame)
 *   DIR/NAME/index.txt  "K UTIME_US POINTS" per frame, frame K in DIR/NAME/KKKKK.pcd
 *                       (PCD binary_compressed, x y z rgba, person cloud only)
 *   DIR/NAME/sumflow-rR.f32  cache of the per-frame SUMFLOW sums (R = 1 with
 *                       the flow's outlier rejection, 0 without); rebuilt when
 *                       missing or not matching the index
 * Every file is written atomically (temporary name, fsync, rename), the set's
 * two lists last, so a set with lists is complete.
 * Reading allocates (tools only). Errors: negative MM_E* with "FILE:LINE:
 * reason" in err. */
#ifndef MM_RGBDREC_H
#define MM_RGBDREC_H

#include <stddef.h>
#include <stdint.h>
#include "mm_opts.h"
#include "mm_sumflow.h"
#include "mm_voxel.h"

#define MM_RGBDREC_MAGIC "# mimic rgbd v1"

typedef struct {
  char name[MM_NAME_LEN];
  int32_t subject;       /* -1 when the source has none */
  int n_frames;
  int64_t *utime;        /* per frame, microseconds from the first frame */
  int32_t *points;       /* per frame, point count of its PCD */
} mm_rgbdrec_t;

typedef struct {
  int32_t subject;
  char action[MM_NAME_LEN];
  int rec;               /* index into the set's recordings */
  int64_t t0, t1;        /* microseconds on that recording's clock */
} mm_rgbdrec_seg_t;

typedef struct {
  char dir[MM_PATH_LEN];
  int n_rec, n_seg;
  mm_rgbdrec_t *rec;
  mm_rgbdrec_seg_t *seg;
} mm_rgbdrec_set_t;

#define MM_RGBDREC_MAX_FRAMES 1000000   /* 9 hours at 30 fps */

int mm_rgbdrec_open(const char *dir, mm_rgbdrec_set_t *s, char *err, size_t errlen);
/* The parser behind it, on open streams (FILE *): open_index returns the
 * index of a named recording (NULL: cannot open); the parser closes it. dir
 * only names the files in messages and frame paths. */
typedef void *(*mm_rgbdrec_open_index_fn)(const void *user, const char *name);
int mm_rgbdrec_parse(const char *dir, void *recordings, void *segments, mm_rgbdrec_open_index_fn open_index,
                     const void *user, mm_rgbdrec_set_t *s, char *err, size_t errlen);
void mm_rgbdrec_close(mm_rgbdrec_set_t *s);
/* Index of the recording called name, or MM_ENOTFOUND. */
int mm_rgbdrec_find(const mm_rgbdrec_set_t *s, const char *name);
/* Frame k of recording r: *pts (malloc'd, caller frees) and its count. */
int mm_rgbdrec_read(const mm_rgbdrec_set_t *s, int r, int k, mm_cloud_point_t **pts, int *n, char *err,
                    size_t errlen);
/* The per-frame SUMFLOW sums of recording r: *raw = n_frames x
 * MM_SUMFLOW_DIM floats (malloc'd), row k = the cell sums of the flow from
 * frame k-1 to frame k (row 0 and frames without flow: zeros), not
 * normalised: mm_rgbdrec_descriptor() pools and normalises them. Computed
 * once and cached beside the frames (see above). */
int mm_rgbdrec_sumflow(const mm_rgbdrec_set_t *s, int r, int reject, float **raw, char *err, size_t errlen);

/* SUMFLOW sequence descriptor (F x 192) of the span [t0, t1] of a recording
 * whose per-frame sums are raw (n frames, times utime): F instants evenly
 * spaced from t0 to t1 (F = 1: the middle). pool = 0: the thesis' frame
 * descriptor of the frame nearest each instant (its flow from the frame
 * before), L2-normalised. pool = 1: the sums of every frame between the
 * midpoints to the neighbouring instants, added and then normalised (all
 * the motion of the span, not F samples of it). */
int mm_rgbdrec_descriptor(const float *raw, const int64_t *utime, int n, int64_t t0, int64_t t1, int frames,
                          int pool, float *out);

/* Writer: one recording. */
typedef struct {
  char dir[MM_PATH_LEN], name[MM_NAME_LEN];
  void *index;           /* FILE * of the index's temporary file */
  int k;
} mm_rgbdrec_writer_t;

int mm_rgbdrec_writer_open(mm_rgbdrec_writer_t *w, const char *set_dir, const char *name, char *err,
                           size_t errlen);
int mm_rgbdrec_writer_frame(mm_rgbdrec_writer_t *w, int64_t utime, const mm_cloud_point_t *pts, int n,
                            char *err, size_t errlen);
/* Renames the index into place; returns frames written or MM_E*. */
int mm_rgbdrec_writer_close(mm_rgbdrec_writer_t *w, char *err, size_t errlen);
/* Writes DIR/recordings.txt and DIR/segments.txt (atomically). */
int mm_rgbdrec_write_lists(const char *dir, const mm_rgbdrec_set_t *s, const char *const *sources, char *err,
                           size_t errlen);

#endif
