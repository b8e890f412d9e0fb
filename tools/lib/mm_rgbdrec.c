/* RGB-D recordings on disk: lists, frames, the SUMFLOW cache (mm_rgbdrec.h). */
#include "mm_rgbdrec.h"
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "mm_error.h"
#include "mm_flow.h"
#include "mm_pcd.h"

#define LINE_MAX_LEN 1024
#define CACHE_MAGIC 0x31465344u /* "DSF1" little-endian */

static int fail(char *err, size_t errlen, int rc, const char *fmt, const char *a, int line, const char *why)
{
  if (err && errlen)
    snprintf(err, errlen, fmt, a, line, why);
  return rc;
}

/* Reads the next non-comment line; 1 = got one, 0 = EOF. */
static int next_line(FILE *f, char *buf, size_t n, int *line)
{
  while (fgets(buf, (int)n, f)) {
    (*line)++;
    char *p = buf;
    while (*p == ' ' || *p == '\t')
      p++;
    if (*p == '#' || *p == '\n' || *p == '\r' || !*p)
      continue;
    return 1;
  }
  return 0;
}

static int read_index(FILE *f, const char *path, mm_rgbdrec_t *r, char *err, size_t errlen)
{
  char buf[LINE_MAX_LEN];
  if (!f)
    return fail(err, errlen, MM_EIO, "%s:%d: %s", path, 0, "cannot open");
  r->utime = malloc((size_t)(r->n_frames > 0 ? r->n_frames : 1) * sizeof *r->utime);
  r->points = malloc((size_t)(r->n_frames > 0 ? r->n_frames : 1) * sizeof *r->points);
  if (!r->utime || !r->points)
    return MM_ENOMEM;
  int line = 0, k = 0, rc = 0;
  while (!rc && next_line(f, buf, sizeof buf, &line)) {
    int kk, pts;
    long long t;
    char extra;
    if (sscanf(buf, "%d %lld %d %c", &kk, &t, &pts, &extra) != 3)
      rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line, "expected 'K UTIME_US POINTS'");
    else if (k >= r->n_frames)
      rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line, "more frames than recordings.txt says");
    else if (kk != k)
      rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line, "frame numbers must count 0, 1, 2, ...");
    else if (pts < 0 || (k > 0 && t <= r->utime[k - 1]))
      rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line, "negative point count or time not increasing");
    else {
      r->utime[k] = t;
      r->points[k] = pts;
      k++;
    }
  }
  if (!rc && k != r->n_frames)
    rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line, "fewer frames than recordings.txt says");
  return rc;
}

int mm_rgbdrec_find(const mm_rgbdrec_set_t *s, const char *name)
{
  for (int i = 0; i < s->n_rec; i++)
    if (!strcmp(s->rec[i].name, name))
      return i;
  return MM_ENOTFOUND;
}

int mm_rgbdrec_parse(const char *dir, void *recordings, void *segments, mm_rgbdrec_open_index_fn open_index,
                     const void *user, mm_rgbdrec_set_t *s, char *err, size_t errlen)
{
  memset(s, 0, sizeof *s);
  snprintf(s->dir, sizeof s->dir, "%s", dir);
  char path[MM_PATH_LEN + 64], ipath[MM_PATH_LEN * 2 + 64], buf[LINE_MAX_LEN];
  snprintf(path, sizeof path, "%s/recordings.txt", dir);
  FILE *f = recordings;
  int line = 0, rc = 0, cap = 0;
  if (!fgets(buf, sizeof buf, f) || strncmp(buf, MM_RGBDREC_MAGIC, strlen(MM_RGBDREC_MAGIC)))
    return fail(err, errlen, MM_EFORMAT, "%s:%d: %s", path, 1, "not a mimic RGB-D recording set (first line)");
  line = 1;
  while (!rc && next_line(f, buf, sizeof buf, &line)) {
    char name[LINE_MAX_LEN];
    int subj, nf;
    if (sscanf(buf, "%1023s %d %d", name, &subj, &nf) != 3 || nf < 1 || nf > MM_RGBDREC_MAX_FRAMES ||
        strlen(name) >= MM_NAME_LEN || strchr(name, '/') || !strcmp(name, "..") || !strcmp(name, ".")) {
      rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line,
                "expected 'NAME SUBJECT FRAMES SOURCE' (a plain name, 1 <= FRAMES <= 1000000)");
      break;
    }
    if (mm_rgbdrec_find(s, name) >= 0) {
      rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line, "recording listed twice");
      break;
    }
    if (s->n_rec == cap) {
      cap = cap ? 2 * cap : 16;
      mm_rgbdrec_t *nr = realloc(s->rec, (size_t)cap * sizeof *nr);
      if (!nr) {
        rc = MM_ENOMEM;
        break;
      }
      s->rec = nr;
    }
    mm_rgbdrec_t *r = &s->rec[s->n_rec];
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    r->subject = subj;
    r->n_frames = nf;
    s->n_rec++;
    snprintf(ipath, sizeof ipath, "%s/%s/index.txt", dir, name);
    FILE *ix = open_index ? open_index(user, name) : NULL;
    rc = read_index(ix, ipath, r, err, errlen);
    if (ix)
      fclose(ix);
  }
  if (!rc && s->n_rec == 0)
    rc = fail(err, errlen, MM_EEMPTY, "%s:%d: %s", path, line, "no recording");
  snprintf(path, sizeof path, "%s/segments.txt", dir);
  f = segments;
  if (!rc && !f)
    rc = fail(err, errlen, MM_EIO, "%s:%d: %s", path, 0, "cannot open");
  line = 0;
  cap = 0;
  while (!rc && next_line(f, buf, sizeof buf, &line)) {
    char action[LINE_MAX_LEN], name[LINE_MAX_LEN];
    int subj;
    long long t0, t1;
    if (sscanf(buf, "%d %1023s %1023s %lld %lld", &subj, action, name, &t0, &t1) != 5 ||
        strlen(action) >= MM_NAME_LEN || t1 < t0 || t0 < 0) {
      rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line,
                "expected 'SUBJECT ACTION NAME T0_US T1_US' with 0 <= T0 <= T1");
      break;
    }
    int r = mm_rgbdrec_find(s, name);
    if (r < 0) {
      rc = fail(err, errlen, MM_EPARSE, "%s:%d: %s", path, line, "no such recording in recordings.txt");
      break;
    }
    if (s->n_seg == cap) {
      cap = cap ? 2 * cap : 64;
      mm_rgbdrec_seg_t *ns = realloc(s->seg, (size_t)cap * sizeof *ns);
      if (!ns) {
        rc = MM_ENOMEM;
        break;
      }
      s->seg = ns;
    }
    mm_rgbdrec_seg_t *g = &s->seg[s->n_seg++];
    g->subject = subj;
    snprintf(g->action, sizeof g->action, "%s", action);
    g->rec = r;
    g->t0 = t0;
    g->t1 = t1;
  }
  if (rc)
    mm_rgbdrec_close(s);
  return rc;
}

static void *open_index_file(const void *user, const char *name)
{
  char path[MM_PATH_LEN * 2 + 64];
  snprintf(path, sizeof path, "%s/%s/index.txt", (const char *)user, name);
  return fopen(path, "r");
}

int mm_rgbdrec_open(const char *dir, mm_rgbdrec_set_t *s, char *err, size_t errlen)
{
  memset(s, 0, sizeof *s);
  char path[MM_PATH_LEN + 64];
  snprintf(path, sizeof path, "%s/recordings.txt", dir);
  FILE *fr = fopen(path, "r");
  if (!fr)
    return fail(err, errlen, MM_EIO, "%s:%d: %s (render with mimic render-rgbd --out DIR)", path, 0,
                strerror(errno));
  snprintf(path, sizeof path, "%s/segments.txt", dir);
  FILE *fs = fopen(path, "r");
  int rc = mm_rgbdrec_parse(dir, fr, fs, open_index_file, dir, s, err, errlen);
  fclose(fr);
  if (fs)
    fclose(fs);
  return rc;
}

void mm_rgbdrec_close(mm_rgbdrec_set_t *s)
{
  for (int i = 0; i < s->n_rec; i++) {
    free(s->rec[i].utime);
    free(s->rec[i].points);
  }
  free(s->rec);
  free(s->seg);
  memset(s, 0, sizeof *s);
}

int mm_rgbdrec_read(const mm_rgbdrec_set_t *s, int r, int k, mm_cloud_point_t **pts, int *n, char *err,
                    size_t errlen)
{
  *pts = NULL;
  *n = 0;
  if (r < 0 || r >= s->n_rec || k < 0 || k >= s->rec[r].n_frames)
    return MM_EINVAL;
  char path[MM_PATH_LEN * 2 + 64];
  snprintf(path, sizeof path, "%s/%s/%05d.pcd", s->dir, s->rec[r].name, k);
  mm_pcd_info_t info;
  int rc = mm_pcd_read(path, true, pts, &info, err, errlen);
  if (rc)
    return rc;
  if (info.n_points > (long)MM_PCD_MAX_POINTS) {
    free(*pts);
    *pts = NULL;
    return MM_ERANGE;
  }
  *n = (int)info.n_points;
  return 0;
}

/* ------------------------------------------------------------ SUMFLOW cache */

static int cache_load(const char *path, const mm_rgbdrec_t *r, int reject, float *raw)
{
  FILE *f = fopen(path, "rb");
  if (!f)
    return -1;
  uint32_t h[4];
  int ok = fread(h, sizeof h, 1, f) == 1 && h[0] == CACHE_MAGIC && h[1] == (uint32_t)r->n_frames &&
           h[2] == MM_SUMFLOW_DIM && h[3] == (uint32_t)reject;
  for (int k = 0; ok && k < r->n_frames; k++) {
    int64_t t;
    ok = fread(&t, sizeof t, 1, f) == 1 && t == r->utime[k];
  }
  ok = ok && fread(raw, sizeof(float) * MM_SUMFLOW_DIM, (size_t)r->n_frames, f) == (size_t)r->n_frames;
  fclose(f);
  return ok ? 0 : -1;
}

static void cache_store(const char *path, const mm_rgbdrec_t *r, int reject, const float *raw)
{
  char tmp[MM_PATH_LEN * 2 + 96];
  snprintf(tmp, sizeof tmp, "%s.tmp.%d", path, (int)getpid());
  FILE *f = fopen(tmp, "wb");
  if (!f)
    return; /* a cache: not being able to write it costs time, not results */
  uint32_t h[4] = {CACHE_MAGIC, (uint32_t)r->n_frames, MM_SUMFLOW_DIM, (uint32_t)reject};
  int ok = fwrite(h, sizeof h, 1, f) == 1;
  for (int k = 0; ok && k < r->n_frames; k++)
    ok = fwrite(&r->utime[k], sizeof r->utime[k], 1, f) == 1;
  ok = ok && fwrite(raw, sizeof(float) * MM_SUMFLOW_DIM, (size_t)r->n_frames, f) == (size_t)r->n_frames;
  ok = fflush(f) == 0 && fsync(fileno(f)) == 0 && ok;
  if (fclose(f) != 0 || !ok || rename(tmp, path) != 0)
    unlink(tmp);
}

int mm_rgbdrec_sumflow(const mm_rgbdrec_set_t *s, int r, int reject, float **raw, char *err, size_t errlen)
{
  *raw = NULL;
  if (r < 0 || r >= s->n_rec)
    return MM_EINVAL;
  const mm_rgbdrec_t *rec = &s->rec[r];
  float *out = calloc((size_t)rec->n_frames * MM_SUMFLOW_DIM, sizeof(float));
  if (!out)
    return MM_ENOMEM;
  char path[MM_PATH_LEN * 2 + 64];
  snprintf(path, sizeof path, "%s/%s/sumflow-r%d.f32", s->dir, rec->name, reject ? 1 : 0);
  if (cache_load(path, rec, reject ? 1 : 0, out) == 0) {
    *raw = out;
    return 0;
  }
  memset(out, 0, (size_t)rec->n_frames * MM_SUMFLOW_DIM * sizeof(float));
  int cap = 1;
  for (int k = 0; k < rec->n_frames; k++)
    if (rec->points[k] > cap)
      cap = rec->points[k];
  mm_flow_cfg_t fc;
  mm_flow_defaults(&fc);
  if (!reject)
    fc.reciprocal = fc.reject_slow = fc.reject_isolated = false;
  size_t fw = mm_flow_work_size(&fc, cap);
  void *work = malloc(fw);
  mm_flow_vec_t *vec = malloc((size_t)cap * sizeof *vec);
  mm_flow_t fl;
  int rc = 0;
  if (!work || !vec || mm_flow_init(&fl, &fc, cap, work, fw))
    rc = MM_ENOMEM;
  for (int k = 0; !rc && k < rec->n_frames; k++) {
    mm_cloud_point_t *pts = NULL;
    int n = 0;
    rc = mm_rgbdrec_read(s, r, k, &pts, &n, err, errlen);
    if (!rc && n != rec->points[k]) {
      snprintf(err, errlen, "%s/%s/%05d.pcd: %d points, index.txt says %d", s->dir, rec->name, k, n,
               rec->points[k]);
      rc = MM_EFORMAT;
    }
    if (!rc) {
      mm_cloud_t c = {pts, n, n, rec->utime[k]};
      int m = mm_flow_push(&fl, &c, vec, cap);
      mm_sumflow_grid_t g;
      if (m < 0) {
        snprintf(err, errlen, "%s/%s/%05d.pcd: flow: %s", s->dir, rec->name, k, mm_strerror(m));
        rc = m;
      } else if (m > 0 && mm_sumflow_grid(mm_flow_target(&fl), 1, 1.0f, &g) == 0) {
        mm_sumflow_accumulate(vec, m, &g, out + (size_t)k * MM_SUMFLOW_DIM);
      }
      if (n == 0) /* an empty frame breaks the stream: no flow across it */
        mm_flow_reset(&fl);
    }
    free(pts);
  }
  free(work);
  free(vec);
  if (rc) {
    free(out);
    return rc;
  }
  cache_store(path, rec, reject ? 1 : 0, out);
  *raw = out;
  return 0;
}

/* First frame with utime >= t (n when none). */
static int lower_bound(const int64_t *utime, int n, double t)
{
  int lo = 0, hi = n;
  while (lo < hi) {
    int mid = (lo + hi) / 2;
    if ((double)utime[mid] < t)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

static int nearest_frame(const int64_t *utime, int n, double t)
{
  int k = lower_bound(utime, n, t);
  if (k == n)
    return n - 1;
  if (k > 0 && t - (double)utime[k - 1] <= (double)utime[k] - t)
    k--;
  return k;
}

int mm_rgbdrec_descriptor(const float *raw, const int64_t *utime, int n, int64_t t0, int64_t t1, int frames,
                          int pool, float *out)
{
  if (!raw || !utime || n < 1 || frames < 1 || t1 < t0 || !out)
    return MM_EINVAL;
  memset(out, 0, (size_t)frames * MM_SUMFLOW_DIM * sizeof(float));
  double step = frames == 1 ? 0.0 : (double)(t1 - t0) / (frames - 1);
  for (int q = 0; q < frames; q++) {
    double tq = frames == 1 ? 0.5 * (double)(t0 + t1) : (double)t0 + step * q;
    float *o = out + (size_t)q * MM_SUMFLOW_DIM;
    int any = 0;
    if (pool) {
      /* [a, b): from the midpoint to the previous instant to the one to the
       * next; the last instant's span is closed, F = 1 takes all of it */
      double a = frames == 1 ? (double)t0 : fmax((double)t0, tq - 0.5 * step);
      double b = frames == 1 ? (double)t1 : fmin((double)t1, tq + 0.5 * step);
      int last = q == frames - 1;
      for (int k = lower_bound(utime, n, a); k < n; k++) {
        if ((double)utime[k] > b || (!last && (double)utime[k] == b))
          break;
        for (int i = 0; i < MM_SUMFLOW_DIM; i++)
          o[i] += raw[(size_t)k * MM_SUMFLOW_DIM + i];
        any = 1;
      }
    }
    if (!any) { /* the thesis' frame descriptor (or a span shorter than a frame) */
      int k = nearest_frame(utime, n, tq);
      if (k == 0 && n > 1)
        k = 1; /* frame 0 has no flow */
      memcpy(o, raw + (size_t)k * MM_SUMFLOW_DIM, MM_SUMFLOW_DIM * sizeof(float));
    }
    mm_sumflow_normalise(o);
  }
  return 0;
}

/* ------------------------------------------------------------ writing */

int mm_rgbdrec_writer_open(mm_rgbdrec_writer_t *w, const char *set_dir, const char *name, char *err,
                           size_t errlen)
{
  memset(w, 0, sizeof *w);
  if (strlen(name) >= MM_NAME_LEN || strchr(name, '/') || strchr(name, ' '))
    return fail(err, errlen, MM_EINVAL, "%s:%d: %s", name, 0, "recording names are plain words");
  snprintf(w->dir, sizeof w->dir, "%s", set_dir);
  snprintf(w->name, sizeof w->name, "%s", name);
  char path[MM_PATH_LEN * 2 + 64];
  snprintf(path, sizeof path, "%s/%s", set_dir, name);
  if (mkdir(set_dir, 0755) && errno != EEXIST)
    return fail(err, errlen, MM_EIO, "%s:%d: %s", set_dir, 0, strerror(errno));
  if (mkdir(path, 0755) && errno != EEXIST)
    return fail(err, errlen, MM_EIO, "%s:%d: %s", path, 0, strerror(errno));
  /* a stale cache must not outlive the frames it was computed from */
  for (int r = 0; r < 2; r++) {
    snprintf(path, sizeof path, "%s/%s/sumflow-r%d.f32", set_dir, name, r);
    unlink(path);
  }
  snprintf(path, sizeof path, "%s/%s/index.txt.tmp", set_dir, name);
  FILE *f = fopen(path, "w");
  if (!f)
    return fail(err, errlen, MM_EIO, "%s:%d: %s", path, 0, strerror(errno));
  fprintf(f, "# K UTIME_US POINTS: frame K is %%05d.pcd (binary_compressed x y z rgba, metres, camera frame)\n");
  w->index = f;
  return 0;
}

int mm_rgbdrec_writer_frame(mm_rgbdrec_writer_t *w, int64_t utime, const mm_cloud_point_t *pts, int n,
                            char *err, size_t errlen)
{
  if (!w->index)
    return MM_EINVAL;
  char path[MM_PATH_LEN * 2 + 64];
  snprintf(path, sizeof path, "%s/%s/%05d.pcd", w->dir, w->name, w->k);
  int rc = mm_pcd_write(path, pts, n, 0, 0, MM_PCD_BINARY_COMPRESSED, err, errlen);
  if (rc)
    return rc;
  fprintf(w->index, "%d %lld %d\n", w->k, (long long)utime, n);
  w->k++;
  return 0;
}

static int close_atomic(FILE *f, const char *tmp, const char *path, char *err, size_t errlen)
{
  int ok = fflush(f) == 0 && fsync(fileno(f)) == 0 && !ferror(f);
  ok = fclose(f) == 0 && ok;
  if (!ok || rename(tmp, path) != 0) {
    unlink(tmp);
    return fail(err, errlen, MM_EIO, "%s:%d: %s", path, 0, "write failed");
  }
  return 0;
}

int mm_rgbdrec_writer_close(mm_rgbdrec_writer_t *w, char *err, size_t errlen)
{
  if (!w->index)
    return MM_EINVAL;
  char tmp[MM_PATH_LEN * 2 + 64], path[MM_PATH_LEN * 2 + 64];
  snprintf(tmp, sizeof tmp, "%s/%s/index.txt.tmp", w->dir, w->name);
  snprintf(path, sizeof path, "%s/%s/index.txt", w->dir, w->name);
  int rc = close_atomic(w->index, tmp, path, err, errlen);
  w->index = NULL;
  return rc ? rc : w->k;
}

int mm_rgbdrec_write_lists(const char *dir, const mm_rgbdrec_set_t *s, const char *const *sources, char *err,
                           size_t errlen)
{
  char tmp[MM_PATH_LEN + 64], path[MM_PATH_LEN + 64];
  snprintf(tmp, sizeof tmp, "%s/recordings.txt.tmp", dir);
  snprintf(path, sizeof path, "%s/recordings.txt", dir);
  FILE *f = fopen(tmp, "w");
  if (!f)
    return fail(err, errlen, MM_EIO, "%s:%d: %s", tmp, 0, strerror(errno));
  fprintf(f, "%s\n# NAME SUBJECT FRAMES SOURCE\n", MM_RGBDREC_MAGIC);
  for (int i = 0; i < s->n_rec; i++)
    fprintf(f, "%s %d %d %s\n", s->rec[i].name, s->rec[i].subject, s->rec[i].n_frames,
            sources && sources[i] ? sources[i] : "-");
  int rc = close_atomic(f, tmp, path, err, errlen);
  if (rc)
    return rc;
  snprintf(tmp, sizeof tmp, "%s/segments.txt.tmp", dir);
  snprintf(path, sizeof path, "%s/segments.txt", dir);
  f = fopen(tmp, "w");
  if (!f)
    return fail(err, errlen, MM_EIO, "%s:%d: %s", tmp, 0, strerror(errno));
  fprintf(f, "# SUBJECT ACTION RECORDING T0_US T1_US (microseconds on the recording's clock)\n");
  for (int i = 0; i < s->n_seg; i++)
    fprintf(f, "%d %s %s %lld %lld\n", s->seg[i].subject, s->seg[i].action, s->rec[s->seg[i].rec].name,
            (long long)s->seg[i].t0, (long long)s->seg[i].t1);
  return close_atomic(f, tmp, path, err, errlen);
}
