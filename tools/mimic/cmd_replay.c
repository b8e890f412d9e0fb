/* mimic replay: publish a recording as mimic skeleton_t at its own timing.
 *
 *   mimic replay FILE [--format F] [--segment ACTION] [--lcm-url URL]
 *                [--channel SKELETON] [--speed X] [--loop] [--log OUT] [--json]
 *
 * Timing: frame i is sent at t0 + (loop offset + utime_i) / speed on
 * CLOCK_MONOTONIC, slept to with absolute deadlines (no drift; a late frame
 * is sent at once, never skipped). --speed 0 sends as fast as possible.
 * Message fields: utime = CLOCK_REALTIME at sending, in microseconds (LCM's
 * convention; mimicd judges staleness by arrival on its own clock, so the
 * value is informational). seq = CLOCK_REALTIME microseconds at the start of
 * the replay + frames sent so far: strictly increasing within a run, across
 * --loop passes, and across successive runs feeding the same mimicd.
 * --log OUT writes an LCM event log (OUT.tmp, flushed as it goes, renamed to
 * OUT at the end, also after SIGINT). Without --lcm-url nothing is sent and
 * nothing sleeps: the events get the timestamps the frames would have been
 * sent at (speed 0 counts as 1), so lcm-logplayer replays them at the
 * recording's pace.
 * --clouds SETDIR: also publish the RGB-D recording of the same name from
 * that set (mimic render-rgbd) as point_cloud_t on --cloud-channel
 * (POINT_CLOUD), each frame at its own time on the same clock, interleaved
 * with the skeleton frames; seq = the cloud's frame index, utime = sending
 * time, as for the skeleton. */
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <lcm/lcm.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>
#include "mimic_point_cloud_t.h"
#include "mimic_skeleton_t.h"
#include "mm_cmd.h"
#include "mm_error.h"
#include "mm_lcmconv.h"
#include "mm_rec.h"
#include "mm_rgbdrec.h"

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig) { (void)sig; stop_flag = 1; }

static int64_t clock_ns(clockid_t id)
{
  struct timespec ts;
  clock_gettime(id, &ts);
  return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static void sleep_until(int64_t t_ns)
{
  struct timespec ts = {(time_t)(t_ns / 1000000000LL), (long)(t_ns % 1000000000LL)};
  /* EINTR (SIGINT) returns early; the caller checks stop_flag. */
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
}

static void usage(FILE *f)
{
  fprintf(f,
          "usage: mimic replay FILE [--format utkinect|amc|bvh|spl] [--segment ACTION]\n"
          "                    [--lcm-url URL] [--channel SKELETON] [--speed X] [--loop]\n"
          "                    [--log OUT] [--json] [--labels FILE] [--asf FILE] [--allow-udpm]\n"
          "                    [--clouds SETDIR] [--cloud-channel POINT_CLOUD]\n"
          "  --lcm-url is required unless --log is given; udpm:// needs --allow-udpm.\n");
}

typedef struct {
  lcm_t *lcm;
  lcm_eventlog_t *log;
  const char *channel;
  uint8_t *buf;
  int buflen;
} sink_t;

/* The RGB-D recording replayed beside the skeleton (--clouds). */
typedef struct {
  mm_rgbdrec_set_t set;
  int rec, next;          /* recording, next frame to send */
  const char *channel;
  int64_t sent, errors;
  uint8_t *buf;           /* log encoding buffer */
  int buflen;
} clouds_t;

static int log_event(sink_t *s, const char *channel, int64_t stamp_us, const uint8_t *data, int n)
{
  lcm_eventlog_event_t ev = {0};
  ev.timestamp = stamp_us;
  ev.channellen = (int32_t)strlen(channel);
  ev.channel = (char *)channel;
  ev.datalen = n;
  ev.data = (void *)data;
  return n < 0 || lcm_eventlog_write_event(s->log, &ev) != 0 ? -1 : 0;
}

/* Sends cloud frames k of the recording with utime <= limit_us (recording
 * clock) at their own deadlines; seq = k, utime = the sending time. */
static int send_clouds(sink_t *s, clouds_t *cl, int64_t pass_off_us, int64_t limit_us, int64_t t0, double tscale,
                       int64_t wall0_us)
{
  static mimic_point_cloud_t m; /* 320 KB of fixed arrays: not on the stack */
  const mm_rgbdrec_t *r = &cl->set.rec[cl->rec];
  while (cl->next < r->n_frames && r->utime[cl->next] <= limit_us && !stop_flag) {
    int k = cl->next++;
    int64_t rel_us = pass_off_us + r->utime[k];
    int64_t due_ns = t0 + (int64_t)((double)rel_us * 1000.0 * tscale), stamp_us;
    if (s->lcm) {
      while (tscale > 0 && !stop_flag && clock_ns(CLOCK_MONOTONIC) < due_ns)
        sleep_until(due_ns);
      stamp_us = clock_ns(CLOCK_REALTIME) / 1000;
    } else {
      stamp_us = wall0_us + (int64_t)((double)rel_us * tscale);
    }
    mm_cloud_point_t *pts = NULL;
    int n = 0;
    char err[512];
    if (mm_rgbdrec_read(&cl->set, cl->rec, k, &pts, &n, err, sizeof err)) {
      fprintf(stderr, "mimic replay: %s\n", err);
      return -1;
    }
    if (n > MIMIC_POINT_CLOUD_T_MAX_POINTS) {
      fprintf(stderr, "mimic replay: cloud frame %d: %d points, the message holds %d: the rest are dropped\n", k,
              n, MIMIC_POINT_CLOUD_T_MAX_POINTS);
      n = MIMIC_POINT_CLOUD_T_MAX_POINTS;
    }
    for (int i = 0; i < n; i++) {
      m.xyz[i][0] = pts[i].x, m.xyz[i][1] = pts[i].y, m.xyz[i][2] = pts[i].z;
      m.rgb[i] = (int32_t)(((uint32_t)pts[i].r << 16) | ((uint32_t)pts[i].g << 8) | pts[i].b);
    }
    free(pts);
    m.utime = stamp_us;
    m.seq = k;
    m.person_id = 0;
    m.frame = (char *)"camera";
    m.num_points = n;
    if (s->lcm && mimic_point_cloud_t_publish(s->lcm, cl->channel, &m) != 0)
      cl->errors++;
    if (s->log) {
      int len = mimic_point_cloud_t_encode(cl->buf, 0, cl->buflen, &m);
      if (log_event(s, cl->channel, stamp_us, cl->buf, len))
        return -1;
    }
    cl->sent++;
  }
  return 0;
}

static int open_lcm(const char *url, bool allow_udpm, sink_t *s)
{
  if (!strncmp(url, "udpm://", 7) && !allow_udpm) {
    fprintf(stderr, "mimic replay: refusing multicast %s (pass --allow-udpm to force)\n", url);
    return 2;
  }
  s->lcm = lcm_create(url);
  if (!s->lcm) {
    fprintf(stderr, "mimic replay: lcm_create(%s) failed\n", url);
    return 1;
  }
  int fd = lcm_get_fileno(s->lcm);
  if (fd < 0) {
    /* tcpq with no hub: lcm_create succeeds but there is no socket. */
    fprintf(stderr, "mimic replay: cannot connect to %s (is the hub running?)\n", url);
    lcm_destroy(s->lcm);
    s->lcm = NULL;
    return 1;
  }
  if (!strncmp(url, "tcpq://", 7)) {
    int one = 1;
    if (setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one))
      fprintf(stderr, "mimic replay: TCP_NODELAY: %s\n", strerror(errno));
  }
  return 0;
}

static int finish_log(sink_t *s, const char *tmp, const char *out)
{
  if (!s->log) return 0;
  int bad = fflush(s->log->f) != 0 || fsync(fileno(s->log->f)) != 0;
  lcm_eventlog_destroy(s->log);
  s->log = NULL;
  if (bad || rename(tmp, out)) {
    fprintf(stderr, "mimic replay: cannot finish log %s: %s\n", out, strerror(errno));
    return 1;
  }
  return 0;
}

MM_CMD(replay, "publish a recording (UTKinect, ASF/AMC, BVH, SPL) as SKELETON at its own timing")
{
  static const struct option lo[] = {
    {"format", required_argument, 0, 'f'}, {"segment", required_argument, 0, 's'},
    {"lcm-url", required_argument, 0, 'u'}, {"channel", required_argument, 0, 'c'},
    {"speed", required_argument, 0, 'x'},  {"loop", no_argument, 0, 'L'},
    {"log", required_argument, 0, 'o'},    {"json", no_argument, 0, 'j'},
    {"labels", required_argument, 0, 'l'}, {"asf", required_argument, 0, 'a'},
    {"allow-udpm", no_argument, 0, 'U'},   {"help", no_argument, 0, 'h'},
    {"clouds", required_argument, 0, 'C'}, {"cloud-channel", required_argument, 0, 'K'},
    {0, 0, 0, 0},
  };
  mm_rec_opts_t o = {0};
  int fmt = MM_FMT_AUTO, c;
  const char *url = NULL, *channel = "SKELETON", *log_path = NULL, *clouds_dir = NULL;
  static clouds_t cl;
  memset(&cl, 0, sizeof cl);
  cl.channel = "POINT_CLOUD";
  double speed = 1.0;
  bool loop = false, json = false, allow_udpm = false;
  optind = 1;
  while ((c = getopt_long(argc, argv, "f:s:u:c:x:Lo:jl:a:Uh", lo, NULL)) != -1) {
    char *end;
    switch (c) {
    case 'f':
      fmt = mm_rec_fmt_from_name(optarg);
      if (fmt < 0) { fprintf(stderr, "mimic replay: unknown format '%s'\n", optarg); return 2; }
      break;
    case 's': o.segment = optarg; break;
    case 'u': url = optarg; break;
    case 'c': channel = optarg; break;
    case 'x':
      speed = strtod(optarg, &end);
      if (end == optarg || *end || !isfinite(speed) || speed < 0) {
        fprintf(stderr, "mimic replay: --speed needs a number >= 0\n");
        return 2;
      }
      break;
    case 'L': loop = true; break;
    case 'o': log_path = optarg; break;
    case 'j': json = true; break;
    case 'l': o.labels_path = optarg; break;
    case 'a': o.asf_path = optarg; break;
    case 'U': allow_udpm = true; break;
    case 'C': clouds_dir = optarg; break;
    case 'K': cl.channel = optarg; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (optind != argc - 1 || (!url && !log_path) || !channel[0]) { usage(stderr); return 2; }
  if (loop && !url) {
    fprintf(stderr, "mimic replay: --loop needs --lcm-url (a log-only run would never end)\n");
    return 2;
  }
  mm_rec_t rec;
  char err[512];
  if (mm_rec_load(argv[optind], (mm_rec_fmt_t)fmt, &o, &rec, err, sizeof err) < 0) {
    fprintf(stderr, "mimic replay: %s\n", err);
    return 1;
  }
  if (clouds_dir) {
    if (mm_rgbdrec_open(clouds_dir, &cl.set, err, sizeof err) ||
        (cl.rec = mm_rgbdrec_find(&cl.set, rec.seq_name)) < 0) {
      if (cl.set.rec)
        snprintf(err, sizeof err, "%s: no RGB-D recording named %s (recordings.txt)", clouds_dir, rec.seq_name);
      fprintf(stderr, "mimic replay: %s\n", err);
      mm_rgbdrec_close(&cl.set);
      mm_rec_free(&rec);
      return 1;
    }
    if (rec.segment[0]) {
      fprintf(stderr, "mimic replay: --clouds replays whole recordings (not with --segment)\n");
      mm_rgbdrec_close(&cl.set);
      mm_rec_free(&rec);
      return 2;
    }
    mimic_point_cloud_t *probe = calloc(1, sizeof *probe);
    if (probe)
      probe->frame = (char *)"camera"; /* the size LCM computes includes the string */
    cl.buflen = probe ? mimic_point_cloud_t_encoded_size(probe) + 64 : 0;
    free(probe);
    cl.buf = malloc((size_t)cl.buflen + 1);
  }
  sink_t s = {0};
  s.channel = channel;
  int rc = url ? open_lcm(url, allow_udpm, &s) : 0;
  char tmp[MM_PATH_LEN + 8];
  if (rc == 0 && log_path) {
    snprintf(tmp, sizeof tmp, "%s.tmp", log_path);
    s.log = lcm_eventlog_create(tmp, "w");
    if (!s.log) {
      fprintf(stderr, "mimic replay: cannot create %s: %s\n", tmp, strerror(errno));
      rc = 1;
    }
  }
  mimic_skeleton_t msg;
  s.buflen = mimic_skeleton_t_encoded_size(&msg);
  s.buf = malloc((size_t)s.buflen);
  if (rc == 0 && !s.buf) rc = 1;
  if (rc) {
    if (s.lcm) lcm_destroy(s.lcm);
    if (s.log) { lcm_eventlog_destroy(s.log); unlink(tmp); }
    free(s.buf);
    mm_rec_free(&rec);
    return rc;
  }

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);

  /* One pass lasts the recording plus one nominal frame period, so a loop
   * does not send two frames at the same instant. */
  int64_t period_us = rec.rate_hz > 0 ? (int64_t)(1e6 / rec.rate_hz) : 33333;
  int64_t pass_us = rec.frames[rec.n_frames - 1].utime + period_us;
  double tscale = speed > 0 ? 1.0 / speed : (url ? 0.0 : 1.0);
  const int64_t t0 = clock_ns(CLOCK_MONOTONIC), wall0_us = clock_ns(CLOCK_REALTIME) / 1000;
  int64_t sent = 0, max_late_ns = 0, passes = 0, pub_errors = 0, first_us = 0, last_us = 0;
  int pub_run = 0;
  for (int64_t pass = 0; !stop_flag && (pass == 0 || loop); pass++) {
    passes++;
    cl.next = 0;
    for (int i = 0; i < rec.n_frames && !stop_flag; i++) {
      /* the clouds recorded up to this skeleton frame go first */
      if (clouds_dir && send_clouds(&s, &cl, pass * pass_us, rec.frames[i].utime, t0, tscale, wall0_us)) {
        rc = 1;
        stop_flag = 1;
        break;
      }
      int64_t rel_us = pass * pass_us + rec.frames[i].utime;
      int64_t due_ns = t0 + (int64_t)((double)rel_us * 1000.0 * tscale);
      int64_t stamp_us;
      if (s.lcm) {
        if (tscale > 0) {
          while (!stop_flag && clock_ns(CLOCK_MONOTONIC) < due_ns) sleep_until(due_ns);
          if (stop_flag) break;
          int64_t late = clock_ns(CLOCK_MONOTONIC) - due_ns;
          if (late > max_late_ns) max_late_ns = late;
        }
        stamp_us = clock_ns(CLOCK_REALTIME) / 1000;
      } else {
        stamp_us = wall0_us + (int64_t)((double)rel_us * tscale);
      }
      if (sent == 0) first_us = stamp_us;
      last_us = stamp_us;
      mm_skel_to_lcm(&rec.frames[i], &msg);
      msg.utime = stamp_us;
      msg.seq = wall0_us + sent;
      if (s.lcm && mimic_skeleton_t_publish(s.lcm, channel, &msg) != 0) {
        pub_errors++;
        /* The hub went away: stop rather than loop on errors forever. */
        if (++pub_run >= 30) {
          fprintf(stderr, "mimic replay: %d publishes in a row failed, giving up\n", pub_run);
          stop_flag = 1;
        }
      } else {
        pub_run = 0;
      }
      if (s.log) {
        int n = mimic_skeleton_t_encode(s.buf, 0, s.buflen, &msg);
        lcm_eventlog_event_t ev = {0};
        ev.timestamp = stamp_us;
        ev.channellen = (int32_t)strlen(channel);
        ev.channel = (char *)channel;
        ev.datalen = n;
        ev.data = s.buf;
        if (n < 0 || lcm_eventlog_write_event(s.log, &ev) != 0) {
          fprintf(stderr, "mimic replay: writing the log failed: %s\n", strerror(errno));
          stop_flag = 1;
          rc = 1;
          break;
        }
        /* Flush as we go: an interrupted replay keeps what it sent. */
        if (s.lcm || (sent & 255) == 255) fflush(s.log->f);
      }
      sent++;
    }
    if (clouds_dir && !stop_flag && send_clouds(&s, &cl, pass * pass_us, INT64_MAX, t0, tscale, wall0_us))
      rc = 1;
  }
  /* Live: the wall time it took; log only: the span of the log's timestamps. */
  double dur = s.lcm ? (double)(clock_ns(CLOCK_MONOTONIC) - t0) * 1e-9 : (double)(last_us - first_us) * 1e-6;
  if (finish_log(&s, tmp, log_path)) rc = 1;
  if (s.lcm) lcm_destroy(s.lcm);
  if (pub_errors) {
    fprintf(stderr, "mimic replay: %lld publish errors (hub gone?)\n", (long long)pub_errors);
    rc = 1;
  }
  if (json) {
    json_t *j = json_object();
    json_object_set_new(j, "file", json_string(rec.path));
    json_object_set_new(j, "format", json_string(mm_rec_fmt_name(rec.fmt)));
    if (rec.segment[0]) json_object_set_new(j, "segment", json_string(rec.segment));
    json_object_set_new(j, "channel", json_string(channel));
    json_object_set_new(j, "frames_sent", json_integer(sent));
    json_object_set_new(j, "passes", json_integer(passes));
    json_object_set_new(j, "duration_s", json_real(dur));
    json_object_set_new(j, "rate_hz", json_real(dur > 0 && sent > 1 ? (double)(sent - 1) / dur : 0));
    json_object_set_new(j, "recording_rate_hz", json_real(rec.rate_hz));
    json_object_set_new(j, "speed", json_real(speed));
    json_object_set_new(j, "max_late_ms", json_real((double)max_late_ns * 1e-6));
    json_object_set_new(j, "publish_errors", json_integer(pub_errors));
    json_object_set_new(j, "interrupted", json_boolean(stop_flag != 0));
    if (log_path) json_object_set_new(j, "log", json_string(log_path));
    if (clouds_dir) {
      json_object_set_new(j, "clouds_sent", json_integer(cl.sent));
      json_object_set_new(j, "cloud_publish_errors", json_integer(cl.errors));
    }
    char *txt = json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(8));
    if (txt) printf("%s\n", txt);
    free(txt);
    json_decref(j);
  } else {
    printf("replayed %lld frames of %s in %.3f s (%s%s%s)\n", (long long)sent, rec.path, dur,
           url ? url : "", url && log_path ? ", " : "", log_path ? log_path : "");
  }
  if (clouds_dir) {
    if (cl.errors) {
      fprintf(stderr, "mimic replay: %lld cloud publish errors\n", (long long)cl.errors);
      rc = 1;
    }
    mm_rgbdrec_close(&cl.set);
    free(cl.buf);
  }
  free(s.buf);
  mm_rec_free(&rec);
  return rc;
}
