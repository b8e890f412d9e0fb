/* recognize.h: the state `mimic recognize` shares between its skeleton
 * path (cmd_recognize.c) and its point-cloud path (recognize_sumflow.c).
 * One rz_t per process; LCM handlers get it as their user pointer. */
#ifndef MM_RECOGNIZE_H
#define MM_RECOGNIZE_H

#include <lcm/lcm.h>
#include <stdbool.h>
#include <stdint.h>
#include <time.h>
#include "mm_desc.h"
#include "mm_eval.h"
#include "mm_flow.h"
#include "mm_knn.h"
#include "mm_rec.h"
#include "mm_sumflow.h"

#define RING 2048
#define MAX_WIN_FRAMES 1024

typedef struct {
  /* model */
  mm_desc_cfg_t dc;
  mm_desc_stats_t st;
  mm_knn_t knn;
  void *knn_work;
  int n_classes;
  char class_name[MM_EVAL_MAX_CLASSES][MM_NAME_LEN];
  double window_s, hop_s, speed;
  bool use_sumflow;      /* classify the clouds' SUMFLOW instead of the skeleton */
  int sf_frames, sf_pool;
  bool none_class;       /* --none: a class for the time between actions */
  int none_label;
  /* stream */
  lcm_t *lcm;
  const char *out_channel;
  mm_skeleton_t ring[RING];
  int head, count;
  int32_t person;
  int64_t seq0, last_rx_us, next_eval_t;
  bool have_seq0;
  int64_t n_frames, n_bad, n_published, n_clouds, n_flow_vectors;
  mm_skeleton_t win[MAX_WIN_FRAMES];
  float *desc;
  /* flow on clouds, and the per-frame SUMFLOW sums of the last clouds */
  mm_flow_t flow;
  void *flow_work;
  mm_cloud_point_t *cloud_pts;
  mm_flow_vec_t *flow_out;
  int64_t sf_t[RING];                  /* stream time of each cloud, us */
  int64_t sf_seq[RING];                /* its seq (frame index in the recording) */
  float sf_raw[RING][MM_SUMFLOW_DIM];
  int sf_head, sf_count;
  int64_t sf_next_eval;
  mm_eval_flows_t train_set;           /* the recording set trained on (also maps cloud seq to time) */
  bool have_train_set;
  int truth_rec;                       /* the truth recording in train_set, or -1 */
  /* scoring */
  mm_rec_t truth;
  bool have_truth;
  int64_t n_scored, n_correct;
  int64_t n_none_scored, n_none_correct; /* windows overlapping no segment (--none) */
  int seg_votes[MM_REC_MAX_SEGMENTS][MM_EVAL_MAX_CLASSES];
} rz_t;

int64_t rz_now_us(clockid_t id);
int rz_class_of(const rz_t *z, const char *name);
/* Publishes the 1-NN result r (class distances cd) for a window. */
void rz_publish(rz_t *z, const mm_knn_result_t *r, const double *cd, int64_t w_start, int64_t w_end);
/* Scores a window [ta, tb] given in the truth recording's own time (s):
 * against the segment holding at least half of it, or, with --none, as
 * "none" when it overlaps no segment at all. */
void rz_score_time(rz_t *z, double ta, double tb, int label);

/* SUMFLOW model: windows of every labelled segment of the recording set
 * dir (subject `exclude` left out). */
int rz_sf_train(rz_t *z, const char *dir, int exclude);
/* POINT_CLOUD handler: flow, SUMFLOW, and with a SUMFLOW model every hop
 * the last window is classified. */
void rz_on_cloud(const lcm_recv_buf_t *rb, const char *ch, void *user);

#endif
