/* The box-push experiment (see mm_exp_box.h, docs/experiments.md). */
#include "mm_bench.h"
#include "mm_exp_box.h"
#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "mm_error.h"
#include "mm_plot.h"
#include "mm_rand.h"
#include "mm_scene.h"
#include "mm_sim.h"
#include "../mimic/mm_simcmd.h" /* model lookup shared with the sim commands */

#define BOX_W 0.20      /* box extent along the arm (radial), m */
#define BOX_D 0.30      /* box extent along the push (tangential), m */
#define BOX_MASS 1.0    /* kg */
#define BOX_MU 1.0
#define TABLE_MU 0.2
#define ARM_MU 1.0
#define TABLE_GAP 0.075 /* table top below the lowest flange height: the forearm's half width + 2 cm */
#define HOLD_S 1.0      /* robot settles at the GMR start before the push */
#define AFTER_S 1.5     /* and holds the end pose after it */
#define FOREARM_IN 0.40 /* box centre this far inside the flange's radius */

void mm_exp_box_defaults(mm_exp_box_cfg_t *c)
{
  memset(c, 0, sizeof *c);
  c->T = 1750;
  c->kmin = 1;
  c->kmax = 8;
  c->reps = 25;
  c->seed = 1;
  c->target_m = 0.45;
  c->tempo = 3.0;
  c->sweep_scale = 1.5;
  c->q_perturb = 1.0 * M_PI / 180.0;
  c->box_perturb = 0.002;
  c->yaw_perturb = 1.0 * M_PI / 180.0;
}

typedef struct {
  const mm_robot_t *r;
  const double *path;  /* ticks x 3 GMR joint path */
  int ticks;
  double radius, table_h, box_h;
  int flange;
  double tempo; /* seconds of reproduction per second of the GMR path */
} box_task_t;

/* Builds the scene: a static table under the sweep and the box on it, the
 * face the arm pushes on the ray at angle ang from axis 1, from radius
 * radius - BOX_W / 2 to radius + BOX_W / 2. */
static int make_scene(const box_task_t *tk, double ang, double dx, double dy, double dyaw, mm_scene_t *sc)
{
  char txt[1024], err[MM_SCENE_ERR_LEN];
  /* ang is the direction of the ray from axis 1 that the pushed face lies
   * on: the forearm's horizontal projection is such a ray (all its offsets
   * are in the arm's vertical plane), so it meets the face flat, not on a
   * corner. The box centre is BOX_D / 2 ahead of that face. */
  double bx = tk->radius * cos(ang) - 0.5 * BOX_D * sin(ang) + dx;
  double by = tk->radius * sin(ang) + 0.5 * BOX_D * cos(ang) + dy;
  /* a 1 m square static table ahead of the box along the sweep, its near
   * edge 0.30 m from axis 1, clear of the robot's column */
  double tc = 0.80, ta = ang + 0.30;
  snprintf(txt, sizeof txt,
           "table name=table pos=%.6f,%.6f,0 size=1.0,1.0,%.6f mass=0 mu=%.3f top=0.04 leg=0.06 yaw=%.6f\n"
           "box name=box pos=%.6f,%.6f,%.6f size=%.3f,%.3f,%.6f mass=%.3f mu=%.3f yaw=%.6f rgba=0.85,0.55,0.15\n",
           tc * cos(ta), tc * sin(ta), tk->table_h, TABLE_MU, ta * 180 / M_PI, bx, by, tk->table_h, BOX_W, BOX_D,
           tk->box_h, BOX_MASS, BOX_MU, (ang + dyaw) * 180 / M_PI);
  mm_scene_init(sc);
  return mm_scene_parse(sc, txt, strlen(txt), "<box-push>", err, sizeof err);
}

/* One reproduction: returns the box's covered distance (m) in the floor
 * plane, or NAN when the sim failed. q_off perturbs the start pose. */
static double reproduce(const box_task_t *tk, double ang, const double *q_off, double dx, double dy, double dyaw)
{
  static mm_sim_t sim; /* large; must not move after create */
  mm_scene_t *sc = malloc(sizeof *sc);
  if (!sc) return NAN;
  double d = NAN;
  if (make_scene(tk, ang, dx, dy, dyaw, sc) < 0) goto out;
  mm_sim_cfg_t cfg;
  mm_sim_defaults(&cfg);
  /* A smooth forearm: the Comau is bolted down (no floor contacts), so
   * cfg.mu only sets its friction with the box. */
  cfg.mu = ARM_MU;
  double q0[MM_MAX_DOF] = {0}, tgt[MM_MAX_DOF] = {0};
  for (int j = 0; j < 3; j++) {
    q0[j] = tk->path[j] + q_off[j];
    tgt[j] = tk->path[j];
  }
  if (mm_sim_create(&sim, tk->r, sc, &cfg, q0) < 0) goto out;
  mm_sim_set_targets(&sim, tgt);
  mm_vec3_t p0, p1;
  mm_quat_t qq;
  /* the box settles on the table while the arm goes to the start */
  mm_sim_step_to(&sim, HOLD_S);
  mm_sim_object_pose(&sim, 1, &p0, &qq);
  for (int t = 0; t < tk->ticks; t++) {
    for (int j = 0; j < 3; j++) tgt[j] = tk->path[(size_t)t * 3 + j];
    mm_sim_set_targets(&sim, tgt);
    mm_sim_step_to(&sim, HOLD_S + (t + 1) * tk->tempo / 30.0);
    if (getenv("MM_EXP_TRACE")) {
      mm_vec3_t bp;
      mm_quat_t bq;
      mm_sim_object_pose(&sim, 1, &bp, &bq);
      fprintf(stderr, "t %2d a1 %.3f box %.3f %.3f %.3f yaw %.3f\n", t, sim.st.q[0], bp.x, bp.y, bp.z,
              2 * atan2(bq.z, bq.w));
    }
  }
  mm_sim_step_to(&sim, HOLD_S + tk->ticks * tk->tempo / 30.0 + AFTER_S);
  mm_sim_object_pose(&sim, 1, &p1, &qq);
  d = hypot(p1.x - p0.x, p1.y - p0.y);
  mm_sim_destroy(&sim);
out:
  free(sc);
  return d;
}

static int load_demos(const mm_exp_box_cfg_t *c, const mm_robot_t *r, mm_exp_demo_t *demos, int cap, int *n,
                      char *err, size_t errlen)
{
  char pat[4096], lab[4096];
  snprintf(pat, sizeof pat, "%s/joints_s*_e*.txt", c->joints_dir);
  if (c->labels) snprintf(lab, sizeof lab, "%s", c->labels);
  else {
    snprintf(lab, sizeof lab, "%s/actionLabel_modified.txt", c->joints_dir);
    if (access(lab, R_OK) != 0) snprintf(lab, sizeof lab, "%s/actionLabel.txt", c->joints_dir);
  }
  glob_t g;
  if (glob(pat, 0, NULL, &g) != 0) {
    snprintf(err, errlen, "no UTKinect recordings %s", pat);
    return MM_ENOTFOUND;
  }
  static const char *const jn[3] = {"axis1", "axis2", "axis3"};
  *n = 0;
  for (size_t i = 0; i < g.gl_pathc && *n < cap; i++) {
    mm_rec_t rec;
    mm_rec_opts_t o;
    memset(&o, 0, sizeof o);
    o.segment = "push";
    o.labels_path = lab;
    char e2[512];
    if (mm_rec_load(g.gl_pathv[i], MM_FMT_UTK, &o, &rec, e2, sizeof e2) < 0) {
      if (c->verbose) fprintf(stderr, "box-push: skipped %s\n", e2);
      continue;
    }
    if (mm_exp_retarget(r, "comau", &rec, 2.0, jn, 3, &demos[*n], e2, sizeof e2) == 0) (*n)++;
    else if (c->verbose) fprintf(stderr, "box-push: skipped %s\n", e2);
    mm_rec_free(&rec);
  }
  globfree(&g);
  if (*n < 2) {
    snprintf(err, errlen, "only %d push demonstrations under %s (labels %s)", *n, c->joints_dir, lab);
    return MM_EEMPTY;
  }
  return 0;
}

static void plot(const mm_exp_box_cfg_t *c, const mm_exp_demo_t *demos, int n, const double *path,
                 const double *sd, int ticks)
{
  mm_plot_panel_t *pn = calloc(3, sizeof *pn);
  double *tx = malloc(sizeof(double) * (size_t)ticks), *lo = malloc(sizeof(double) * 3 * (size_t)ticks),
         *hi = malloc(sizeof(double) * 3 * (size_t)ticks), *yd = malloc(sizeof(double) * 3 * 64 * 2000),
         *xd = malloc(sizeof(double) * 64 * 2000), *gy = malloc(sizeof(double) * 3 * (size_t)ticks);
  if (!pn || !tx || !lo || !hi || !yd || !xd || !gy) goto out;
  static const char *const names[3] = {"axis 1", "axis 2", "axis 3"};
  for (int t = 0; t < ticks; t++) tx[t] = (double)t / (ticks - 1);
  for (int j = 0; j < 3; j++) {
    mm_plot_panel_t *p = &pn[j];
    p->title = names[j];
    p->xlabel = "time (normalised)";
    p->ylabel = "joint angle (rad)";
    for (int t = 0; t < ticks; t++) {
      gy[j * ticks + t] = path[(size_t)t * 3 + j];
      lo[j * ticks + t] = path[(size_t)t * 3 + j] - 2 * sd[(size_t)t * 3 + j];
      hi[j * ticks + t] = path[(size_t)t * 3 + j] + 2 * sd[(size_t)t * 3 + j];
    }
    p->bands[p->n_bands++] = (mm_plot_band_t){ticks, tx, lo + j * ticks, hi + j * ticks, MM_PLOT_RED};
    for (int i = 0; i < n && i < 64; i++) {
      int m = demos[i].n < 2000 ? demos[i].n : 2000;
      double *xs = xd + (size_t)i * 2000, *ys = yd + ((size_t)j * 64 + i) * 2000;
      for (int t = 0; t < m; t++) {
        xs[t] = (double)t / (m - 1);
        ys[t] = demos[i].q[(size_t)t * 3 + j];
      }
      p->series[p->n_series++] = (mm_plot_series_t){m, xs, ys, MM_PLOT_BLUE, MM_PLOT_LINE, 1.0};
    }
    p->series[p->n_series++] = (mm_plot_series_t){ticks, tx, gy + j * ticks, MM_PLOT_RED, MM_PLOT_LINE, 3.0};
  }
  int rc = mm_plot_write(c->plot, "box push: demonstrations (blue), GMR mean +- 2 sd (red)", pn, 3, 1500, 520);
  if (rc < 0) fprintf(stderr, "box-push: plot %s: %s\n", c->plot, mm_strerror(rc));
out:
  free(pn);
  free(tx);
  free(lo);
  free(hi);
  free(yd);
  free(xd);
  free(gy);
}

int mm_exp_box_run(const mm_exp_box_cfg_t *c, mm_exp_box_result_t *res, char *err, size_t errlen)
{
  memset(res, 0, sizeof *res);
  if (c->reps < 1 || c->reps > MM_EXP_BOX_MAX_REPS || c->T < 10 || !c->joints_dir) return MM_EINVAL;
  mm_robot_t *r = calloc(1, sizeof *r);
  mm_exp_demo_t demos[64];
  memset(demos, 0, sizeof demos);
  int n = 0, rc;
  double *x = NULL, *path = NULL, *sd = NULL, *cmd = NULL;
  mm_gmm_t *g = calloc(1, sizeof *g);
  mm_gmr_t *gmr = calloc(1, sizeof *gmr);
  if (!r || !g || !gmr) { rc = MM_ENOMEM; goto out; }
  if ((rc = mm_simcmd_load_robot("mimic experiment box-push", "comau", r)) < 0) {
    snprintf(err, errlen, "no Comau model");
    goto out;
  }
  if ((rc = load_demos(c, r, demos, 64, &n, err, errlen)) < 0) goto out;
  res->n_demos = n;
  double dur = 0;
  for (int i = 0; i < n; i++) {
    dur += (demos[i].n - 1) / 30.0;
    snprintf(res->demo_names[i], sizeof res->demo_names[i], "%s", demos[i].name);
  }
  dur /= n;
  res->duration_s = dur;
  if ((rc = mm_exp_align(demos, n, c->T, &x)) < 0) { snprintf(err, errlen, "align: %s", mm_strerror(rc)); goto out; }
  if ((rc = mm_exp_fit_gmr(x, n * c->T, 4, c->kmin, c->kmax, c->seed, g, gmr)) < 0) {
    snprintf(err, errlen, "GMM/GMR: %s", mm_strerror(rc));
    goto out;
  }
  res->k = g->k;
  res->T = c->T;
  int ticks = (int)lround(dur * 30.0) + 1;
  res->ticks = ticks;
  path = malloc(sizeof(double) * 3 * (size_t)ticks);
  sd = malloc(sizeof(double) * 3 * (size_t)ticks);
  if (!path || !sd) { rc = MM_ENOMEM; goto out; }
  for (int t = 0; t < ticks; t++) {
    double tin = (double)t / (ticks - 1), cov[9];
    mm_gmr_query(gmr, &tin, path + (size_t)t * 3, cov, NULL);
    for (int j = 0; j < 3; j++) sd[(size_t)t * 3 + j] = sqrt(cov[j * 3 + j] > 0 ? cov[j * 3 + j] : 0);
  }
  /* Peak joint accelerations: the GMR path and each raw demonstration at
   * the 30 Hz of the loop (the chain's commands). */
  double raw[64], rawj[3][64];
  res->gmr_peak_acc = 0;
  for (int j = 0; j < 3; j++) {
    res->gmr_peak_acc_j[j] = mm_exp_peak_acc(path, ticks, 3, j, 1 / 30.0);
    if (res->gmr_peak_acc_j[j] > res->gmr_peak_acc) res->gmr_peak_acc = res->gmr_peak_acc_j[j];
  }
  for (int i = 0; i < n; i++) {
    raw[i] = 0;
    for (int j = 0; j < 3; j++) {
      rawj[j][i] = mm_exp_peak_acc(demos[i].q, demos[i].n, 3, j, 1 / 30.0);
      if (rawj[j][i] > raw[i]) raw[i] = rawj[j][i];
    }
  }
  for (int j = 0; j < 3; j++) {
    qsort(rawj[j], n, sizeof(double), mm_bench_cmp_double);
    res->raw_peak_acc_median_j[j] = n % 2 ? rawj[j][n / 2] : 0.5 * (rawj[j][n / 2 - 1] + rawj[j][n / 2]);
  }
  qsort(raw, n, sizeof(double), mm_bench_cmp_double);
  res->raw_peak_acc_median = n % 2 ? raw[n / 2] : 0.5 * (raw[n / 2 - 1] + raw[n / 2]);
  res->raw_peak_acc_max = raw[n - 1];
  res->acc_ratio = res->raw_peak_acc_median / res->gmr_peak_acc;

  /* Scene placement from the nominal path (docs/experiments.md): the
   * table top 12 cm below the lowest flange height of the push, the box
   * (24 cm above the highest flange height) centred FOREARM_IN inside the
   * flange's mean radius, so the forearm's side sweeps it. Its angle
   * around axis 1 is found by bisection so that the unperturbed
   * reproduction covers target_m. */
  /* The commanded path: the GMR path with axis 1's excursion scaled by
   * sweep_scale about its end value (axes 2, 3 as learned). */
  cmd = malloc(sizeof(double) * 3 * (size_t)ticks);
  if (!cmd) { rc = MM_ENOMEM; goto out; }
  double a1_end = path[(size_t)(ticks - 1) * 3];
  for (int t = 0; t < ticks; t++) {
    cmd[(size_t)t * 3] = a1_end + c->sweep_scale * (path[(size_t)t * 3] - a1_end);
    cmd[(size_t)t * 3 + 1] = path[(size_t)t * 3 + 1];
    cmd[(size_t)t * 3 + 2] = path[(size_t)t * 3 + 2];
  }
  box_task_t tk = {r, cmd, ticks, 0, 0, 0, mm_robot_link(r, "link6"), c->tempo};
  double zmin = INFINITY, zmax = -INFINITY, rad = 0;
  for (int t = 0; t < ticks; t++) {
    double q[MM_MAX_DOF] = {0};
    for (int j = 0; j < 3; j++) q[j] = cmd[(size_t)t * 3 + j];
    mm_vec3_t lp[MM_MAX_LINKS];
    mm_quat_t lq[MM_MAX_LINKS];
    mm_sim_fk(r, q, mm_v3(0, 0, 0), (mm_quat_t){1, 0, 0, 0}, lp, lq);
    mm_vec3_t f = lp[tk.flange];
    if (f.z < zmin) zmin = f.z;
    if (f.z > zmax) zmax = f.z;
    rad += hypot(f.x, f.y) / ticks;
  }
  tk.radius = rad - FOREARM_IN;
  tk.table_h = zmin - TABLE_GAP;
  tk.box_h = zmax - zmin + TABLE_GAP + 0.10;
  double a_start = cmd[0], a_end = cmd[(size_t)(ticks - 1) * 3];
  double half = atan2(0.075, tk.radius); /* the forearm's half width as an angle */
  double lo = a_start + half + 0.02, hi = a_end, zero[3] = {0, 0, 0};
  if (!(hi > lo)) {
    snprintf(err, errlen, "the GMR path sweeps axis 1 from %.3f to %.3f rad: no room for the box", a_start, a_end);
    rc = MM_ERANGE;
    goto out;
  }
  double dlo = reproduce(&tk, lo, zero, 0, 0, 0);
  if (!(dlo >= c->target_m)) {
    snprintf(err, errlen, "the GMR path pushes the box only %.3f m from the earliest placement", dlo);
    rc = MM_ERANGE;
    goto out;
  }
  for (int it = 0; it < 30 && hi - lo > 1e-5; it++) {
    double mid = 0.5 * (lo + hi), dm = reproduce(&tk, mid, zero, 0, 0, 0);
    if (c->verbose) fprintf(stderr, "box-push: placement %.5f rad -> %.4f m\n", mid, dm);
    if (dm >= c->target_m) lo = mid;
    else hi = mid;
  }
  res->box_angle = lo;
  res->box_radius = tk.radius;
  res->table_h = tk.table_h;
  res->nominal_m = reproduce(&tk, lo, zero, 0, 0, 0);

  /* The reproductions: documented random initial perturbations. */
  mm_rand_t rng;
  mm_rand_seed(&rng, c->seed);
  res->reps = c->reps;
  res->min_m = INFINITY;
  res->max_m = -INFINITY;
  for (int k = 0; k < c->reps; k++) {
    double qo[3];
    for (int j = 0; j < 3; j++) qo[j] = c->q_perturb * (2 * mm_rand_uniform(&rng) - 1);
    double dx = c->box_perturb * (2 * mm_rand_uniform(&rng) - 1), dy = c->box_perturb * (2 * mm_rand_uniform(&rng) - 1);
    double dyaw = c->yaw_perturb * (2 * mm_rand_uniform(&rng) - 1);
    res->dist[k] = reproduce(&tk, res->box_angle, qo, dx, dy, dyaw);
    if (c->verbose)
      fprintf(stderr, "box-push: rep %2d dq %+.4f %+.4f %+.4f box %+.4f %+.4f yaw %+.4f -> %.4f m\n", k + 1, qo[0], qo[1],
              qo[2], dx, dy, dyaw, res->dist[k]);
    if (res->dist[k] < res->min_m) res->min_m = res->dist[k];
    if (res->dist[k] > res->max_m) res->max_m = res->dist[k];
  }
  mm_exp_mean_sd(res->dist, c->reps, &res->mean_m, &res->sd_m);
  if (c->plot) plot(c, demos, n, path, sd, ticks);
  rc = 0;
out:
  for (int i = 0; i < n; i++) mm_exp_demo_free(&demos[i]);
  free(x);
  free(path);
  free(sd);
  free(cmd);
  free(g);
  free(gmr);
  free(r);
  return rc;
}
