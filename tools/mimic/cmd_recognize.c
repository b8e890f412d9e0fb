/* mimic recognize: online action recognition on the LCM stream.
 *
 *   mimic recognize --lcm-url URL [--data UTKDIR] [--labels FILE] [--exclude-subject N]
 *        [--window S] [--hop S] [--frames F] [--face] [--channel SKELETON]
 *        [--cloud-channel POINT_CLOUD] [--out-channel MIMIC_ACTION] [--speed X]
 *        [--truth JOINTS_FILE] [--idle-exit S] [--descriptor pos|sumflow] [--clouds DIR] [--pool]
 *        [--none] [--json]
 *
 * Model: 1-NN on d_P sequence descriptors (F frames, default 15) of
 * windows of --window seconds (default 2.0) cut every 0.25 s from every
 * labelled segment of the training recordings (a segment shorter than the
 * window is one sample), standardised with the training statistics. The
 * thesis classified pre-segmented clips only; online, the classifier sees
 * what it was trained on: windows of the same length.
 * Stream: SKELETON frames go into a ring; every --hop seconds of stream
 * time (default 0.5) the last window is classified and a mimic action_t is
 * published on MIMIC_ACTION: label, confidence = 1 - d1/d2 (d1 nearest
 * distance, d2 nearest of another class), per-class scores d1/d_c,
 * window_start/end = utime of the window's first/last frame, latency_us =
 * publication time - window_end utime (both CLOCK_REALTIME, as mimic replay
 * stamps them). A person change or a gap > 1 s restarts the window.
 * --speed X: the stream is replayed X times faster (mimic replay --speed X):
 * stream durations are multiplied by X.
 * Point clouds (point_cloud_t on --cloud-channel) go through the 3D motion
 * flow and SUMFLOW as they come (recognize_sumflow.c). With --descriptor
 * sumflow --clouds DIR the model is SUMFLOW instead: windows of the labelled
 * segments of the RGB-D recording set DIR (mimic render-rgbd), F frames
 * (--pool: pooled, as recognize-eval's), and the clouds' windows are
 * classified every --hop of cloud stream time (mimic replay --clouds).
 * --none: one more class, "none", trained on the windows of the training
 * recordings that overlap no labelled segment (every 0.5 s): the time
 * between actions gets a label of its own instead of the nearest action's.
 * --truth FILE: the UTKinect joints file being replayed: frame index =
 * seq - first seq seen, and every published window is scored against the
 * file's labelled segments (a window counts when >= half of its duration
 * lies in one segment; with --none, a window overlapping no segment is
 * scored as "none"). --idle-exit S: stop after S s without a frame (after the
 * first). On exit: summary line, and JSON last with --json.
 * Never lcm_create(NULL); udpm:// is refused. */
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <lcm/lcm.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include "mimic_action_t.h"
#include "mimic_point_cloud_t.h"
#include "mimic_skeleton_t.h"
#include "mm_cmd.h"
#include "mm_desc.h"
#include "mm_error.h"
#include "mm_eval.h"
#include "mm_flow.h"
#include "mm_knn.h"
#include "mm_lcmconv.h"
#include "mm_rec.h"
#include "mm_sumflow.h"
#include "mm_rgbdrec.h"
#include "recognize.h"

static volatile sig_atomic_t stop_flag;
static void on_signal(int s) { (void)s; stop_flag = 1; }

int64_t rz_now_us(clockid_t id)
{
  struct timespec ts;
  clock_gettime(id, &ts);
  return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

int rz_class_of(const rz_t *z, const char *name)
{
  for (int i = 0; i < z->n_classes; i++)
    if (!strcasecmp(z->class_name[i], name))
      return i;
  return -1;
}

/* Stream time (recording seconds) of a frame. */
static double stream_t(const rz_t *z, const mm_skeleton_t *s) { return (double)s->utime * 1e-6 * z->speed; }

/* Training samples, grown as they come (tools may allocate at start-up). */
typedef struct {
  float *x;
  int32_t *lab;
  int n, cap, dim;
} samples_t;

/* The d_P descriptor of the frames of [ws, we] (recording seconds) as one
 * sample of class lab. */
static void add_window(rz_t *z, samples_t *sm, const mm_skeleton_t *f, int nf, double ws, double we, int lab)
{
  int a = 0, b = nf - 1;
  while (a < nf && f[a].utime * 1e-6 < ws - 1e-9)
    a++;
  while (b > a && f[b].utime * 1e-6 > we + 1e-9)
    b--;
  if (b - a + 1 < 2)
    return;
  if (sm->n == sm->cap) {
    int nc = sm->cap ? 2 * sm->cap : 1024;
    float *nx = realloc(sm->x, (size_t)nc * sm->dim * sizeof(float));
    int32_t *nl = nx ? realloc(sm->lab, (size_t)nc * sizeof(int32_t)) : NULL;
    if (nx)
      sm->x = nx;
    if (!nl)
      return;
    sm->lab = nl;
    sm->cap = nc;
  }
  float *x = sm->x + (size_t)sm->n * sm->dim;
  if (mm_desc_sequence(&z->dc, f + a, b - a + 1, x) == 0) {
    mm_desc_stats_add(&z->st, x, z->dc.frames);
    sm->lab[sm->n++] = lab;
  }
}

/* --none: windows of the training recordings that overlap no labelled
 * segment at all, every 0.5 s, as class "none". */
static int add_none_windows(rz_t *z, samples_t *sm, const char *dir, const char *labels, int exclude, int lab)
{
  char *paths[256], err[512];
  int np = mm_eval_list_utk(dir, paths, 256), added = 0;
  for (int i = 0; i < np; i++) {
    mm_rec_opts_t ro = {0};
    ro.labels_path = labels;
    mm_rec_t rec;
    int subj = -1;
    if (mm_rec_load(paths[i], MM_FMT_UTK, &ro, &rec, err, sizeof err) == 0) {
      if (sscanf(rec.seq_name, "s%d", &subj) == 1 && subj != exclude) {
        double end = rec.frames[rec.n_frames - 1].utime * 1e-6;
        for (double ws = 0; ws + z->window_s <= end; ws += 0.5) {
          double we = ws + z->window_s;
          int clear = 1;
          for (int k = 0; k < rec.n_segments && clear; k++) {
            const mm_rec_segment_t *g = &rec.segments[k];
            if (g->first >= 0 && rec.frames[g->first].utime * 1e-6 <= we && rec.frames[g->last].utime * 1e-6 >= ws)
              clear = 0;
          }
          int before = sm->n;
          if (clear)
            add_window(z, sm, rec.frames, rec.n_frames, ws, we, lab);
          added += sm->n - before;
        }
      }
      mm_rec_free(&rec);
    }
    free(paths[i]);
  }
  return added;
}

static int train(rz_t *z, const char *dir, const char *labels, int exclude)
{
  char err[512];
  mm_eval_clips_t clips;
  int rc = mm_eval_load_utk(dir, labels, &clips, err, sizeof err);
  if (rc) {
    fprintf(stderr, "mimic recognize: %s\n", err);
    return rc;
  }
  z->n_classes = clips.n_classes;
  memcpy(z->class_name, clips.class_name, sizeof z->class_name);
  int dim = mm_desc_seq_dim(&z->dc);
  samples_t sm = {NULL, NULL, 0, 0, dim};
  mm_desc_stats_init(&z->st, mm_desc_frame_dim(z->dc.kind));
  for (int c = 0; c < clips.n; c++) {
    const mm_eval_clip_t *cl = &clips.clip[c];
    if (cl->subject == exclude)
      continue;
    double t0 = cl->frames[0].utime * 1e-6, t1 = cl->frames[cl->n - 1].utime * 1e-6;
    for (double ws = t0;; ws += 0.25) {
      add_window(z, &sm, cl->frames, cl->n, ws, ws + z->window_s > t1 ? t1 : ws + z->window_s, cl->label);
      if (ws + z->window_s >= t1)
        break;
    }
  }
  int n_none = 0;
  if (z->none_class && z->n_classes < MM_EVAL_MAX_CLASSES) {
    z->none_label = z->n_classes++;
    snprintf(z->class_name[z->none_label], MM_NAME_LEN, "none");
    n_none = add_none_windows(z, &sm, dir, labels, exclude, z->none_label);
  }
  mm_desc_stats_finish(&z->st);
  size_t w = mm_knn_work_size(sm.n > 0 ? sm.n : 1, dim, 0);
  z->knn_work = malloc(w);
  z->desc = malloc((size_t)dim * sizeof(float));
  rc = !z->knn_work || !z->desc || mm_knn_init(&z->knn, sm.n > 0 ? sm.n : 1, dim, 0, z->knn_work, w) ? MM_ENOMEM : 0;
  for (int i = 0; !rc && i < sm.n; i++) {
    mm_desc_standardise(&z->st, sm.x + (size_t)i * dim, z->dc.frames);
    mm_knn_add(&z->knn, sm.x + (size_t)i * dim, sm.lab[i]);
  }
  fprintf(stderr, "mimic recognize: model: %d windows of %.2f s from %d segments (%d classes), F = %d%s%s\n", sm.n,
          z->window_s, clips.n, z->n_classes, z->dc.frames, exclude >= 0 ? " (one subject held out)" : "",
          n_none ? ", with 'none' windows between the segments" : "");
  free(sm.x);
  free(sm.lab);
  mm_eval_clips_free(&clips);
  return rc ? rc : sm.n > 0 ? 0 : MM_EEMPTY;
}

/* A skeleton window: from seq numbers to the truth recording's time. */
static void score(rz_t *z, int64_t seq_a, int64_t seq_b, int label)
{
  if (!z->have_truth)
    return;
  int64_t ia = seq_a - z->seq0, ib = seq_b - z->seq0;
  if (ia < 0 || ib >= z->truth.n_frames || ib < ia)
    return;
  rz_score_time(z, z->truth.frames[ia].utime * 1e-6, z->truth.frames[ib].utime * 1e-6, label);
}

void rz_score_time(rz_t *z, double ta, double tb, int label)
{
  if (!z->have_truth || tb < ta)
    return;
  double half = 0.5 * (tb - ta);
  int overlaps = 0;
  for (int k = 0; k < z->truth.n_segments; k++) {
    const mm_rec_segment_t *sg = &z->truth.segments[k];
    if (sg->first < 0)
      continue;
    double sa = z->truth.frames[sg->first].utime * 1e-6, sb = z->truth.frames[sg->last].utime * 1e-6;
    double lo = ta > sa ? ta : sa, hi = tb < sb ? tb : sb;
    overlaps |= hi >= lo;
    if (hi - lo >= half) {
      int t = rz_class_of(z, sg->action);
      z->n_scored++;
      z->n_correct += t == label;
      if (label >= 0 && label < MM_EVAL_MAX_CLASSES)
        z->seg_votes[k][label]++;
      return;
    }
  }
  if (z->none_class && !overlaps) {
    z->n_none_scored++;
    z->n_none_correct += label == z->none_label;
  }
}

void rz_publish(rz_t *z, const mm_knn_result_t *r, const double *cd, int64_t w_start, int64_t w_end)
{
  double d1 = sqrt(r->dist2), d2 = INFINITY;
  for (int c = 0; c < z->n_classes; c++)
    if (c != r->label && sqrt(cd[c]) < d2)
      d2 = sqrt(cd[c]);
  mimic_action_t a;
  memset(&a, 0, sizeof a);
  a.window_start = w_start;
  a.window_end = w_end;
  a.label_id = r->label;
  a.label = z->class_name[r->label];
  a.confidence = (float)(isfinite(d2) && d2 > 0 ? 1.0 - d1 / d2 : 1.0);
  a.num_classes = z->n_classes;
  char *names[MM_EVAL_MAX_CLASSES];
  float scores[MM_EVAL_MAX_CLASSES];
  for (int c = 0; c < z->n_classes; c++) {
    names[c] = z->class_name[c];
    double dc = sqrt(cd[c]);
    scores[c] = (float)(dc > 0 ? (d1 / dc) : 1.0);
  }
  a.class_name = names;
  a.score = scores;
  a.utime = rz_now_us(CLOCK_REALTIME);
  a.latency_us = a.utime - a.window_end;
  mimic_action_t_publish(z->lcm, z->out_channel, &a);
  z->n_published++;
}

static void evaluate(rz_t *z)
{
  const mm_skeleton_t *last = &z->ring[(z->head + RING - 1) % RING];
  double tend = stream_t(z, last);
  int n = 0;
  /* collect the frames of [tend - window, tend], oldest first */
  int first = z->count;
  for (int back = 0; back < z->count; back++) {
    const mm_skeleton_t *s = &z->ring[(z->head + RING - 1 - back) % RING];
    if (tend - stream_t(z, s) > z->window_s + 1e-9)
      break;
    first = z->count - 1 - back;
  }
  for (int i = first; i < z->count && n < MAX_WIN_FRAMES; i++)
    z->win[n++] = z->ring[(z->head + RING - z->count + i) % RING];
  if (n < 2 || stream_t(z, &z->win[n - 1]) - stream_t(z, &z->win[0]) < 0.75 * z->window_s)
    return; /* not enough history yet */
  for (int i = 0; i < n; i++) /* descriptor selects frames by time: use stream time */
    z->win[i].utime = (int64_t)(stream_t(z, &z->win[i]) * 1e6);
  if (mm_desc_sequence(&z->dc, z->win, n, z->desc) != 0)
    return;
  mm_desc_standardise(&z->st, z->desc, z->dc.frames);
  mm_knn_result_t r;
  double cd[MM_EVAL_MAX_CLASSES];
  if (mm_knn_classify(&z->knn, z->desc, &r, cd, z->n_classes) != 0)
    return;
  const mm_skeleton_t *w0 = &z->ring[(z->head + RING - z->count + first) % RING];
  rz_publish(z, &r, cd, w0->utime, last->utime);
  score(z, w0->seq, last->seq, r.label);
}

static void on_skeleton(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
  (void)ch;
  rz_t *z = user;
  static mimic_skeleton_t m;
  if (mimic_skeleton_t_decode(rb->data, 0, (int)rb->data_size, &m) < 0) {
    z->n_bad++;
    return;
  }
  mm_skeleton_t s;
  mm_skel_from_lcm(&m, &s);
  mimic_skeleton_t_decode_cleanup(&m);
  int finite = 1;
  for (int j = 0; j < MM_J_COUNT; j++)
    finite &= isfinite(s.pos[j].x) && isfinite(s.pos[j].y) && isfinite(s.pos[j].z);
  if (!finite) {
    z->n_bad++;
    return;
  }
  if (!z->have_seq0) {
    z->seq0 = s.seq;
    z->have_seq0 = true;
  }
  z->n_frames++;
  z->last_rx_us = rz_now_us(CLOCK_MONOTONIC);
  if (z->count > 0) {
    const mm_skeleton_t *prev = &z->ring[(z->head + RING - 1) % RING];
    double gap = stream_t(z, &s) - stream_t(z, prev);
    if (s.person_id != z->person || gap > 1.0 || gap < 0) {
      z->count = 0;
      z->next_eval_t = 0;
    }
  }
  z->person = s.person_id;
  z->ring[z->head] = s;
  z->head = (z->head + 1) % RING;
  if (z->count < RING)
    z->count++;
  int64_t t_us = (int64_t)(stream_t(z, &s) * 1e6);
  if (z->next_eval_t == 0)
    z->next_eval_t = t_us + (int64_t)(z->window_s * 1e6);
  if (t_us >= z->next_eval_t && !z->use_sumflow) {
    evaluate(z);
    z->next_eval_t = t_us + (int64_t)(z->hop_s * 1e6);
  }
}

static void usage(FILE *f)
{
  fprintf(f, "usage: mimic recognize --lcm-url URL [--data UTKDIR] [--labels FILE] [--exclude-subject N]\n"
             "         [--window S] [--hop S] [--frames F] [--face] [--channel SKELETON]\n"
             "         [--cloud-channel POINT_CLOUD] [--out-channel MIMIC_ACTION] [--speed X]\n"
             "         [--truth JOINTS_FILE] [--idle-exit S] [--descriptor pos|sumflow] [--clouds DIR]\n"
             "         [--pool] [--none] [--json]\n");
}

MM_CMD(recognize, "online action recognition: SKELETON (and point clouds) in, action_t on MIMIC_ACTION out")
{
  static rz_t z;
  memset(&z, 0, sizeof z);
  const char *url = NULL, *data = NULL, *labels = NULL, *channel = "SKELETON", *cchan = "POINT_CLOUD";
  const char *truth = NULL, *descriptor = "pos", *clouds = NULL;
  int exclude = -1, json = 0;
  double idle = 0;
  mm_desc_defaults(&z.dc);
  z.dc.frames = 15;
  z.window_s = 2.0;
  z.hop_s = 0.5;
  z.speed = 1.0;
  z.out_channel = "MIMIC_ACTION";
  static const struct option lo[] = {
    {"lcm-url", 1, 0, 'u'}, {"data", 1, 0, 'd'}, {"labels", 1, 0, 'l'}, {"exclude-subject", 1, 0, 'x'},
    {"window", 1, 0, 'w'}, {"hop", 1, 0, 'H'}, {"frames", 1, 0, 'F'}, {"face", 0, 0, 'a'},
    {"channel", 1, 0, 'c'}, {"cloud-channel", 1, 0, 'C'}, {"out-channel", 1, 0, 'o'}, {"speed", 1, 0, 's'},
    {"truth", 1, 0, 't'}, {"idle-exit", 1, 0, 'i'}, {"descriptor", 1, 0, 'D'}, {"clouds", 1, 0, 'k'},
    {"pool", 0, 0, 'P'}, {"none", 0, 0, 'N'}, {"json", 0, 0, 'j'}, {"help", 0, 0, 'h'}, {0, 0, 0, 0}};
  optind = 1;
  int c;
  while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
    switch (c) {
    case 'u': url = optarg; break;
    case 'd': data = optarg; break;
    case 'l': labels = optarg; break;
    case 'x': exclude = atoi(optarg); break;
    case 'w': z.window_s = atof(optarg); break;
    case 'H': z.hop_s = atof(optarg); break;
    case 'F': z.dc.frames = atoi(optarg); break;
    case 'a': z.dc.face = true; break;
    case 'c': channel = optarg; break;
    case 'C': cchan = optarg; break;
    case 'o': z.out_channel = optarg; break;
    case 's': z.speed = atof(optarg); break;
    case 't': truth = optarg; break;
    case 'i': idle = atof(optarg); break;
    case 'D': descriptor = optarg; break;
    case 'k': clouds = optarg; break;
    case 'P': z.sf_pool = 1; break;
    case 'N': z.none_class = true; break;
    case 'j': json = 1; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (!url || !*url) {
    fprintf(stderr, "mimic recognize: --lcm-url is required (never LCM's default multicast)\n");
    return 2;
  }
  if (!strncmp(url, "udpm://", 7)) {
    fprintf(stderr, "mimic recognize: refusing multicast %s\n", url);
    return 2;
  }
  if (!(z.window_s > 0.1 && z.window_s < 30) || !(z.hop_s > 0.01) || !(z.speed > 0) || z.dc.frames < 1 ||
      z.dc.frames > MM_DESC_MAX_FRAMES || idle < 0) {
    fprintf(stderr, "mimic recognize: bad --window/--hop/--speed/--frames/--idle-exit\n");
    return 2;
  }
  char dbuf[1024];
  if (!data) {
    data = mm_cmd_data_path(dbuf, sizeof dbuf, "utkinect/joints");
  }
  z.use_sumflow = !strcmp(descriptor, "sumflow");
  if (!z.use_sumflow && strcmp(descriptor, "pos")) {
    fprintf(stderr, "mimic recognize: --descriptor pos|sumflow\n");
    return 2;
  }
  if (z.use_sumflow && !clouds) {
    fprintf(stderr, "mimic recognize: --descriptor sumflow trains on an RGB-D recording set: --clouds DIR "
                    "(mimic render-rgbd --out DIR)\n");
    return 2;
  }
  z.sf_frames = z.dc.frames;
  if (z.use_sumflow ? rz_sf_train(&z, clouds, exclude) != 0 : train(&z, data, labels, exclude) != 0)
    return 1;
  if (truth) {
    char err[512];
    mm_rec_opts_t ro = {0};
    ro.labels_path = labels;
    if (mm_rec_load(truth, MM_FMT_UTK, &ro, &z.truth, err, sizeof err)) {
      fprintf(stderr, "mimic recognize: %s\n", err);
      return 1;
    }
    z.have_truth = true;
  }
  z.truth_rec = z.have_train_set && z.have_truth
                    ? mm_rgbdrec_find(z.train_set.set, z.truth.seq_name) /* found once, used every window */
                    : -1;
  mm_flow_cfg_t fc;
  mm_flow_defaults(&fc);
  int cap = MIMIC_POINT_CLOUD_T_MAX_POINTS;
  size_t fw = mm_flow_work_size(&fc, cap);
  z.flow_work = malloc(fw);
  z.cloud_pts = malloc((size_t)cap * sizeof *z.cloud_pts);
  z.flow_out = malloc((size_t)cap * sizeof *z.flow_out);
  if (!z.flow_work || !z.cloud_pts || !z.flow_out || mm_flow_init(&z.flow, &fc, cap, z.flow_work, fw)) {
    fprintf(stderr, "mimic recognize: out of memory\n");
    return 1;
  }
  z.lcm = lcm_create(url);
  if (!z.lcm || lcm_get_fileno(z.lcm) < 0) {
    fprintf(stderr, "mimic recognize: cannot connect to %s (is the hub running?)\n", url);
    if (z.lcm)
      lcm_destroy(z.lcm);
    return 1;
  }
  /* Unsubscribe before lcm_destroy: LCM 1.3.1's tcpq client leaks its copy
   * of each channel name otherwise (LeakSanitizer fails the process). */
  lcm_subscription_t *sub_skel = lcm_subscribe(z.lcm, channel, on_skeleton, &z);
  lcm_subscription_t *sub_cloud = lcm_subscribe(z.lcm, cchan, rz_on_cloud, &z);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  fprintf(stderr, "mimic recognize: listening on %s (%s, %s) -> %s\n", url, channel, cchan, z.out_channel);
  while (!stop_flag) {
    int rc = lcm_handle_timeout(z.lcm, 100);
    if (rc < 0)
      break;
    if (idle > 0 && z.n_frames + z.n_clouds > 0 && rz_now_us(CLOCK_MONOTONIC) - z.last_rx_us > (int64_t)(idle * 1e6))
      break;
  }
  int seg_total = 0, seg_ok = 0;
  if (z.have_truth) {
    for (int k = 0; k < z.truth.n_segments; k++) {
      int best = -1, bv = 0, tot = 0;
      for (int l = 0; l < z.n_classes; l++) {
        tot += z.seg_votes[k][l];
        if (z.seg_votes[k][l] > bv)
          bv = z.seg_votes[k][l], best = l;
      }
      if (tot == 0)
        continue;
      seg_total++;
      seg_ok += best == rz_class_of(&z, z.truth.segments[k].action);
    }
  }
  double acc = z.n_scored ? (double)z.n_correct / z.n_scored : NAN;
  printf("frames %lld, bad %lld, published %lld, clouds %lld; scored windows %lld, correct %lld (%.1f%%); "
         "segments by majority %d/%d\n", (long long)z.n_frames, (long long)z.n_bad, (long long)z.n_published,
         (long long)z.n_clouds, (long long)z.n_scored, (long long)z.n_correct, 100.0 * acc, seg_ok, seg_total);
  if (z.none_class)
    printf("windows between the segments: %lld, called none %lld\n", (long long)z.n_none_scored,
           (long long)z.n_none_correct);
  if (json) {
    json_t *o = json_object();
    json_object_set_new(o, "descriptor", json_string(z.use_sumflow ? "sumflow" : "pos"));
    json_object_set_new(o, "frames", json_integer(z.n_frames));
    json_object_set_new(o, "bad", json_integer(z.n_bad));
    json_object_set_new(o, "published", json_integer(z.n_published));
    json_object_set_new(o, "clouds", json_integer(z.n_clouds));
    json_object_set_new(o, "flow_vectors", json_integer(z.n_flow_vectors));
    json_object_set_new(o, "scored", json_integer(z.n_scored));
    json_object_set_new(o, "correct", json_integer(z.n_correct));
    json_object_set_new(o, "accuracy", isfinite(acc) ? json_real(acc) : json_null());
    if (z.none_class) {
      json_object_set_new(o, "none_scored", json_integer(z.n_none_scored));
      json_object_set_new(o, "none_correct", json_integer(z.n_none_correct));
    }
    json_object_set_new(o, "segments", json_integer(seg_total));
    json_object_set_new(o, "segments_correct", json_integer(seg_ok));
    char *s = json_dumps(o, JSON_COMPACT);
    printf("%s\n", s);
    free(s);
    json_decref(o);
  }
  fflush(stdout);
  lcm_unsubscribe(z.lcm, sub_skel);
  lcm_unsubscribe(z.lcm, sub_cloud);
  lcm_destroy(z.lcm);
  if (z.have_truth)
    mm_rec_free(&z.truth);
  if (z.have_train_set)
    mm_eval_flows_free(&z.train_set);
  free(z.knn_work), free(z.desc), free(z.flow_work), free(z.cloud_pts), free(z.flow_out);
  return 0;
}
