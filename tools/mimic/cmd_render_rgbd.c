/* mimic render-rgbd: RGB-D recordings of people rendered from real skeleton
 * recordings (issue 6 item 5): a clothed body (tools/lib/mm_body.h) around
 * the skeleton of every frame, seen by the virtual Kinect (sim/mm_rgbd.h:
 * 640x480, f = 525) from the recording's own camera position through a
 * Kinect sensor model; the renderer's mask segments the person (in place of
 * the thesis' people tracker) and the person cloud is voxel-filtered at 2 cm
 * as the tracker's output was (thesis 2.5). Whole recordings at 30 fps.
 *
 *   mimic render-rgbd --out DIR [--data UTKDIR] [--labels FILE] [--seq NAME[,NAME...]]
 *                     [--max-seconds S] [--sensor stable|redrawn|ideal] [--color-sigma S]
 *                     [--json] [FILE...]
 *
 * Sources: FILE... (any recording mimic reads: CMU .amc, .bvh, UTKinect
 * joints), or, when none is given, every UTKinect sequence of --data (default
 * $MM_DATA/utkinect/joints); --seq keeps only the named sequences, and
 * --max-seconds cuts each recording (labelled segments past the cut are
 * dropped). The skeleton is interpolated linearly between the source's
 * frames (UTKinect's are sparse, CMU's are at 120 Hz). Output: a recording
 * set (tools/lib/mm_rgbdrec.h: recordings.txt, segments.txt with the
 * UTKinect labels, DIR/NAME/index.txt and KKKKK.pcd). Sensor models:
 * `stable` (default, tools/lib/mm_kinect.h: quantisation a fixed function of
 * the true disparity plus a fixed-pattern error, flicker only at silhouette
 * edges), `redrawn` (sim/mm_rgbd.h: disparity noise redrawn every frame),
 * `ideal` (none). --color-sigma: per-frame colour noise, 0..255 units (3). */
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include "mm_body.h"
#include "mm_cmd.h"
#include "mm_error.h"
#include "mm_eval.h"
#include "mm_kinect.h"
#include "mm_rec.h"
#include "mm_rgbd.h"
#include "mm_rgbdrec.h"
#include "mm_voxel.h"

#define W 640
#define H 480
#define MAX_SOURCES 256

typedef struct {
  mm_render_t rd;
  mm_rgbd_t cam;
  mm_kinect_t kin;
  int stable;
  mm_point_t *pix;
  mm_cloud_point_t *raw, *flt;
  void *vwork;
  mm_voxel_t vox;
} renderer_t;

/* The skeleton at time t: linear between the frames around it. */
static void skel_at(const mm_rec_t *r, int *hint, int64_t t, mm_skeleton_t *out)
{
  int i = *hint;
  while (i + 1 < r->n_frames && r->frames[i + 1].utime <= t)
    i++;
  *hint = i;
  if (i + 1 >= r->n_frames || r->frames[i].utime >= t) {
    *out = r->frames[i];
  } else {
    const mm_skeleton_t *a = &r->frames[i], *b = &r->frames[i + 1];
    mm_body_lerp(a, b, (double)(t - a->utime) / (double)(b->utime - a->utime), out);
  }
  out->utime = t;
}

/* One frame: render, sensor model, person mask, 2 cm voxel filter. */
static int render_frame(renderer_t *R, mm_skeleton_t *s, int *n_out)
{
  if (mm_rgbd_capture(&R->cam, &R->rd, mm_body_draw, s))
    return MM_EIO;
  if (R->stable)
    mm_kinect_apply(&R->kin, R->cam.depth, R->cam.rgb);
  int n = mm_rgbd_cloud(&R->cam, R->pix, W * H, MM_MASK_ANY, 1, MM_RGBD_WORLD);
  if (n < 0)
    n = W * H;
  for (int p = 0; p < n; p++) {
    mm_cloud_point_t *q = &R->raw[p];
    q->x = R->pix[p].x, q->y = R->pix[p].y, q->z = R->pix[p].z;
    q->r = R->pix[p].r, q->g = R->pix[p].g, q->b = R->pix[p].b, q->a = 255;
  }
  mm_cloud_t ci = {R->raw, n, W * H, s->utime}, co = {R->flt, 0, W * H, 0};
  int m = mm_voxel_filter(&R->vox, &ci, &co);
  if (m < 0)
    return m;
  *n_out = m;
  return 0;
}

static int renderer_init(renderer_t *R, const char *sensor, double color_sigma)
{
  memset(R, 0, sizeof *R);
  R->stable = !strcmp(sensor, "stable");
  if (mm_render_init(&R->rd, W, H) || mm_rgbd_init(&R->cam, NULL))
    return MM_EIO;
  R->cam.pose = mm_rgbd_pose_skeleton_frame();
  if (!strcmp(sensor, "redrawn")) {
    mm_rgbd_sensor_kinect(&R->cam.sensor);
    R->cam.sensor.color_sigma = color_sigma;
  }
  mm_kinect_cfg_t kc;
  mm_kinect_defaults(&kc);
  kc.color_sigma = color_sigma;
  if (mm_kinect_init(&R->kin, &kc, W, H))
    return MM_ENOMEM;
  R->pix = malloc((size_t)W * H * sizeof *R->pix);
  R->raw = malloc((size_t)W * H * sizeof *R->raw);
  R->flt = malloc((size_t)W * H * sizeof *R->flt);
  size_t vw = mm_voxel_work_size(W * H);
  R->vwork = malloc(vw);
  if (!R->pix || !R->raw || !R->flt || !R->vwork)
    return MM_ENOMEM;
  return mm_voxel_init(&R->vox, 0.02f, W * H, R->vwork, vw);
}

static void renderer_free(renderer_t *R)
{
  free(R->pix), free(R->raw), free(R->flt), free(R->vwork);
  mm_kinect_free(&R->kin);
  mm_rgbd_free(&R->cam);
  mm_render_free(&R->rd);
}

static int name_listed(const char *list, const char *name)
{
  if (!list)
    return 1;
  size_t l = strlen(name);
  for (const char *p = list; (p = strstr(p, name)) != NULL; p += l)
    if ((p == list || p[-1] == ',') && (p[l] == ',' || !p[l]))
      return 1;
  return 0;
}

static void usage(FILE *f)
{
  fprintf(f, "usage: mimic render-rgbd --out DIR [--data UTKDIR] [--labels FILE] [--seq NAME[,NAME...]]\n"
             "         [--max-seconds S] [--sensor stable|redrawn|ideal] [--color-sigma S] [--json] [FILE...]\n");
}

MM_CMD(render_rgbd, "render clothed-body RGB-D recordings (30 fps person clouds, PCD) of skeleton recordings")
{
  const char *out = NULL, *data = NULL, *labels = NULL, *sensor = "stable", *seqs = NULL;
  double color_sigma = 3.0, max_s = 0;
  int json = 0;
  static const struct option lo[] = {{"out", 1, 0, 'o'}, {"data", 1, 0, 'd'}, {"labels", 1, 0, 'l'},
                                     {"seq", 1, 0, 'q'}, {"max-seconds", 1, 0, 'm'}, {"ideal", 0, 0, 'i'},
                                     {"sensor", 1, 0, 's'}, {"color-sigma", 1, 0, 'c'}, {"json", 0, 0, 'j'},
                                     {"help", 0, 0, 'h'}, {0, 0, 0, 0}};
  optind = 1;
  int c;
  while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
    switch (c) {
    case 'o': out = optarg; break;
    case 'd': data = optarg; break;
    case 'l': labels = optarg; break;
    case 'q': seqs = optarg; break;
    case 'm': max_s = atof(optarg); break;
    case 'i': sensor = "ideal"; break;
    case 's': sensor = optarg; break;
    case 'c': color_sigma = atof(optarg); break;
    case 'j': json = 1; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (!out || max_s < 0 || !(color_sigma >= 0 && color_sigma <= 64) ||
      (strcmp(sensor, "stable") && strcmp(sensor, "redrawn") && strcmp(sensor, "ideal"))) {
    usage(stderr);
    return 2;
  }
  /* the sources */
  char *src[MAX_SOURCES];
  int ns = 0;
  for (int i = optind; i < argc && ns < MAX_SOURCES; i++)
    src[ns++] = strdup(argv[i]);
  if (ns == 0 || data) {
    char dbuf[1024];
    if (!data) {
      data = mm_cmd_data_path(dbuf, sizeof dbuf, "utkinect/joints");
    }
    char *found[MAX_SOURCES];
    int nf = mm_eval_list_utk(data, found, MAX_SOURCES);
    if (nf < 0) {
      fprintf(stderr, "mimic render-rgbd: %s: cannot open directory\n", data);
      return 1;
    }
    for (int i = 0; i < nf; i++)
      if (ns < MAX_SOURCES)
        src[ns++] = found[i];
      else
        free(found[i]);
  }
  renderer_t R;
  if (renderer_init(&R, sensor, color_sigma)) {
    fprintf(stderr, "mimic render-rgbd: renderer init failed\n");
    return 1;
  }
  mm_rgbdrec_set_t set;
  memset(&set, 0, sizeof set);
  set.rec = calloc((size_t)(ns > 0 ? ns : 1), sizeof *set.rec);
  set.seg = calloc((size_t)(ns > 0 ? ns : 1) * MM_REC_MAX_SEGMENTS, sizeof *set.seg);
  const char *used_src[MAX_SOURCES];
  char err[512];
  int rc = set.rec && set.seg ? 0 : 1;
  long total_pts = 0, n_frames = 0;
  struct timespec ta, tb;
  clock_gettime(CLOCK_MONOTONIC, &ta);
  for (int i = 0; i < ns && !rc; i++) {
    mm_rec_opts_t ro = {0};
    ro.labels_path = labels;
    mm_rec_t rec;
    if (mm_rec_load(src[i], MM_FMT_AUTO, &ro, &rec, err, sizeof err)) {
      fprintf(stderr, "mimic render-rgbd: %s\n", err);
      rc = 1;
      break;
    }
    if (!name_listed(seqs, rec.seq_name)) {
      mm_rec_free(&rec);
      continue;
    }
    int64_t dur = rec.frames[rec.n_frames - 1].utime;
    if (max_s > 0 && dur > (int64_t)(max_s * 1e6))
      dur = (int64_t)(max_s * 1e6);
    int nfr = (int)(dur * 30 / 1000000) + 1;
    mm_rgbdrec_writer_t w;
    rc = mm_rgbdrec_writer_open(&w, out, rec.seq_name, err, sizeof err) ? 1 : 0;
    int hint = 0;
    for (int k = 0; k < nfr && !rc; k++) {
      mm_skeleton_t s;
      skel_at(&rec, &hint, ((int64_t)k * 1000000 + 15) / 30, &s);
      int m = 0;
      if (render_frame(&R, &s, &m) || mm_rgbdrec_writer_frame(&w, s.utime, R.flt, m, err, sizeof err))
        rc = 1;
      total_pts += m;
      n_frames++;
    }
    if (!rc && mm_rgbdrec_writer_close(&w, err, sizeof err) < 0)
      rc = 1;
    if (rc) {
      fprintf(stderr, "mimic render-rgbd: %s: %s\n", rec.seq_name, err);
      mm_rec_free(&rec);
      break;
    }
    int subj = -1;
    if (rec.fmt != MM_FMT_UTK || sscanf(rec.seq_name, "s%d_e", &subj) != 1)
      subj = -1; /* other sources' subject numbers are not UTKinect's people */
    mm_rgbdrec_t *r = &set.rec[set.n_rec];
    snprintf(r->name, sizeof r->name, "%s", rec.seq_name);
    r->subject = subj;
    r->n_frames = nfr;
    used_src[set.n_rec] = src[i];
    for (int k = 0; k < rec.n_segments; k++) {
      const mm_rec_segment_t *sg = &rec.segments[k];
      if (sg->first < 0 || sg->last < sg->first || rec.frames[sg->last].utime > dur)
        continue;
      mm_rgbdrec_seg_t *g = &set.seg[set.n_seg++];
      g->subject = subj;
      snprintf(g->action, sizeof g->action, "%s", sg->action);
      g->rec = set.n_rec;
      g->t0 = rec.frames[sg->first].utime;
      g->t1 = rec.frames[sg->last].utime;
    }
    set.n_rec++;
    fprintf(stderr, "mimic render-rgbd: %s: %d frames (%.1f s)\n", rec.seq_name, nfr, dur * 1e-6);
    mm_rec_free(&rec);
  }
  if (!rc && set.n_rec == 0) {
    fprintf(stderr, "mimic render-rgbd: no recording to render (--seq %s)\n", seqs ? seqs : "");
    rc = 1;
  }
  if (!rc && mm_rgbdrec_write_lists(out, &set, used_src, err, sizeof err)) {
    fprintf(stderr, "mimic render-rgbd: %s\n", err);
    rc = 1;
  }
  clock_gettime(CLOCK_MONOTONIC, &tb);
  double secs = (double)(tb.tv_sec - ta.tv_sec) + 1e-9 * (double)(tb.tv_nsec - ta.tv_nsec);
  if (!rc) {
    printf("rendered %d recordings, %ld frames at 30 fps, %d labelled segments, %.0f points a frame after the "
           "2 cm filter (%s sensor), %.0f frames/s\n", set.n_rec, n_frames, set.n_seg,
           n_frames ? (double)total_pts / n_frames : 0.0, sensor, secs > 0 ? n_frames / secs : 0.0);
    if (json) {
      json_t *o = json_pack("{s:i,s:I,s:i,s:f,s:s,s:f,s:f}", "recordings", set.n_rec, "frames", (json_int_t)n_frames,
                            "segments", set.n_seg, "points_per_frame", n_frames ? (double)total_pts / n_frames : 0.0,
                            "sensor", sensor, "color_sigma", color_sigma, "seconds", secs);
      char *js = json_dumps(o, JSON_COMPACT);
      printf("%s\n", js);
      free(js);
      json_decref(o);
    }
  }
  free(set.rec);
  free(set.seg);
  for (int i = 0; i < ns; i++)
    free(src[i]);
  renderer_free(&R);
  return rc;
}
