/* mimic recognize, point-cloud path: the 3D motion flow between successive
 * POINT_CLOUD messages, SUMFLOW per frame, and (with --descriptor sumflow)
 * a 1-NN model of SUMFLOW sequence descriptors trained on the windows of an
 * RGB-D recording set's labelled segments (recognize.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "mimic_point_cloud_t.h"
#include "mm_error.h"
#include "mm_lcmrx.h"
#include "mm_rgbdrec.h"
#include "recognize.h"

#define SF_STEP_US 250000 /* training windows start every 0.25 s, as the skeleton model's */

int rz_sf_train(rz_t *z, const char *dir, int exclude)
{
  char err[512];
  int rc = mm_eval_flows_load(dir, 1, 2, &z->train_set, err, sizeof err);
  if (rc) {
    fprintf(stderr, "mimic recognize: %s (%s)\n", err, mm_strerror(rc));
    return rc;
  }
  z->have_train_set = true;
  const mm_rgbdrec_set_t *s = z->train_set.set;
  int64_t win = (int64_t)(z->window_s * 1e6);
  int cap = 0;
  for (int i = 0; i < s->n_seg; i++)
    cap += 2 + (int)((s->seg[i].t1 - s->seg[i].t0) / SF_STEP_US);
  for (int r = 0; z->none_class && r < s->n_rec; r++)
    cap += 1 + (int)(s->rec[r].utime[s->rec[r].n_frames - 1] / (2 * SF_STEP_US));
  int dim = z->sf_frames * MM_SUMFLOW_DIM;
  size_t w = mm_knn_work_size(cap, dim, 0);
  z->knn_work = malloc(w);
  z->desc = malloc((size_t)dim * sizeof(float));
  if (!z->knn_work || !z->desc || mm_knn_init(&z->knn, cap, dim, 0, z->knn_work, w))
    return MM_ENOMEM;
  z->n_classes = 0;
  int n = 0, nseg = 0;
  for (int i = 0; i < s->n_seg; i++) {
    const mm_rgbdrec_seg_t *g = &s->seg[i];
    int lab = rz_class_of(z, g->action);
    if (lab < 0 && z->n_classes < MM_EVAL_MAX_CLASSES) {
      lab = z->n_classes++;
      snprintf(z->class_name[lab], MM_NAME_LEN, "%s", g->action);
    }
    if (g->subject == exclude || lab < 0)
      continue;
    nseg++;
    const mm_rgbdrec_t *r = &s->rec[g->rec];
    for (int64_t ws = g->t0;; ws += SF_STEP_US) {
      int64_t we = ws + win > g->t1 ? g->t1 : ws + win;
      if (mm_rgbdrec_descriptor(z->train_set.raw[g->rec], r->utime, r->n_frames, ws, we, z->sf_frames, z->sf_pool,
                                z->desc) == 0 &&
          mm_knn_add(&z->knn, z->desc, lab) == 0)
        n++;
      if (ws + win >= g->t1)
        break;
    }
  }
  int n_none = 0;
  if (z->none_class && z->n_classes < MM_EVAL_MAX_CLASSES) {
    /* "none": windows of the labelled recordings that overlap no segment */
    z->none_label = z->n_classes++;
    snprintf(z->class_name[z->none_label], MM_NAME_LEN, "none");
    for (int r = 0; r < s->n_rec; r++) {
      const mm_rgbdrec_t *rec = &s->rec[r];
      if (!z->train_set.raw[r] || rec->subject == exclude)
        continue;
      for (int64_t ws = 0; ws + win <= rec->utime[rec->n_frames - 1]; ws += 2 * SF_STEP_US) {
        int clear = 1;
        for (int i = 0; i < s->n_seg && clear; i++)
          if (s->seg[i].rec == r && s->seg[i].t0 <= ws + win && s->seg[i].t1 >= ws)
            clear = 0;
        if (clear &&
            mm_rgbdrec_descriptor(z->train_set.raw[r], rec->utime, rec->n_frames, ws, ws + win, z->sf_frames,
                                  z->sf_pool, z->desc) == 0 &&
            mm_knn_add(&z->knn, z->desc, z->none_label) == 0)
          n_none++;
      }
    }
    n += n_none;
  }
  fprintf(stderr, "mimic recognize: SUMFLOW model: %d windows of %.2f s from %d segments of %s (%d classes), F = %d%s\n",
          n, z->window_s, nseg, dir, z->n_classes, z->sf_frames, exclude >= 0 ? " (one subject held out)" : "");
  return n > 0 ? 0 : MM_EEMPTY;
}

/* The truth recording's own time of cloud frame k. */
static double cloud_rec_time(const rz_t *z, int64_t k)
{
  if (z->truth_rec >= 0) {
    const mm_rgbdrec_t *r = &((const mm_rgbdrec_set_t *)z->train_set.set)->rec[z->truth_rec];
    if (k >= 0 && k < r->n_frames)
      return r->utime[k] * 1e-6;
  }
  return (double)k / 30.0; /* render-rgbd's rate */
}

static void sf_evaluate(rz_t *z)
{
  static int64_t t[MAX_WIN_FRAMES];
  static float raw[MAX_WIN_FRAMES][MM_SUMFLOW_DIM];
  int last = (z->sf_head + RING - 1) % RING;
  int64_t tend = z->sf_t[last], win = (int64_t)(z->window_s * 1e6);
  int first = z->sf_count;
  for (int back = 0; back < z->sf_count && back < MAX_WIN_FRAMES; back++) {
    int i = (z->sf_head + RING - 1 - back) % RING;
    if (tend - z->sf_t[i] > win)
      break;
    first = z->sf_count - 1 - back;
  }
  int n = 0;
  for (int q = first; q < z->sf_count; q++) {
    int i = (z->sf_head + RING - z->sf_count + q) % RING;
    t[n] = z->sf_t[i];
    memcpy(raw[n], z->sf_raw[i], sizeof raw[n]);
    n++;
  }
  if (n < 2 || (double)(t[n - 1] - t[0]) < 0.75 * (double)win)
    return; /* not enough history yet */
  if (mm_rgbdrec_descriptor(&raw[0][0], t, n, t[0], t[n - 1], z->sf_frames, z->sf_pool, z->desc) != 0)
    return;
  mm_knn_result_t r;
  double cd[MM_EVAL_MAX_CLASSES];
  if (mm_knn_classify(&z->knn, z->desc, &r, cd, z->n_classes) != 0)
    return;
  int i0 = (z->sf_head + RING - z->sf_count + first) % RING;
  rz_publish(z, &r, cd, (int64_t)((double)t[0] / z->speed), (int64_t)((double)t[n - 1] / z->speed));
  rz_score_time(z, cloud_rec_time(z, z->sf_seq[i0]), cloud_rec_time(z, z->sf_seq[last]), r.label);
}

void rz_on_cloud(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
  (void)ch;
  rz_t *z = user;
  static mimic_point_cloud_t m; /* 320 KB of fixed arrays: not on the stack */
  int n = 0;
  if (mm_lcmrx_cloud(rb->data, rb->data_size, &m, z->cloud_pts, MIMIC_POINT_CLOUD_T_MAX_POINTS, &n) != 0) {
    z->n_bad++;
    return;
  }
  /* stream time: a replay at --speed X stamps X times faster; eq. 2.2
   * needs the recording's own time, or every speed would be X times off */
  int64_t t = (int64_t)((double)m.utime * z->speed);
  int64_t seq = m.seq;
  if (z->sf_count > 0) {
    int64_t gap = t - z->sf_t[(z->sf_head + RING - 1) % RING];
    if (gap <= 0 || gap > 1000000) { /* a new stream: no flow and no window across it */
      mm_flow_reset(&z->flow);
      z->sf_count = 0;
      z->sf_next_eval = 0;
    }
  }
  mm_cloud_t c = {z->cloud_pts, n, n, t};
  int k = n > 0 ? mm_flow_push(&z->flow, &c, z->flow_out, MIMIC_POINT_CLOUD_T_MAX_POINTS) : 0;
  if (n == 0)
    mm_flow_reset(&z->flow);
  if (k < 0) {
    z->n_bad++;
    mm_flow_reset(&z->flow);
    return;
  }
  z->n_clouds++;
  z->n_flow_vectors += k;
  z->last_rx_us = rz_now_us(CLOCK_MONOTONIC);
  float *raw = z->sf_raw[z->sf_head];
  memset(raw, 0, MM_SUMFLOW_DIM * sizeof(float));
  mm_sumflow_grid_t g;
  if (k > 0 && mm_sumflow_grid(mm_flow_target(&z->flow), 1, 1.0f, &g) == 0)
    mm_sumflow_accumulate(z->flow_out, k, &g, raw);
  z->sf_t[z->sf_head] = t;
  z->sf_seq[z->sf_head] = seq;
  z->sf_head = (z->sf_head + 1) % RING;
  if (z->sf_count < RING)
    z->sf_count++;
  if (!z->use_sumflow)
    return;
  if (z->sf_next_eval == 0)
    z->sf_next_eval = t + (int64_t)(z->window_s * 1e6);
  if (t >= z->sf_next_eval) {
    sf_evaluate(z);
    z->sf_next_eval = t + (int64_t)(z->hop_s * 1e6);
  }
}
