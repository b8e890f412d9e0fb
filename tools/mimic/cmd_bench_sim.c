/* mimic bench-sim: simulation real-time factor at 1 kHz per robot, and
 * render rates at 640x480 with readback, beside a baseline measured in the
 * same run (a 3-body hinge chain in ODE; a clear+readback-only frame), so
 * numbers from a loaded machine can be read as ratios. */
#include <getopt.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "mm_bench.h"
#include "mm_cmd.h"
#include "mm_render.h"
#include "mm_rgbd.h"
#include "mm_sim.h"
#include "mm_simcmd.h"

/* Simulate `secs` of the robot under 30 Hz sinusoidal commands (small, so
 * a humanoid stays up). Fills wall/cpu seconds; returns 0 or an error. */
static int run_robot(const mm_robot_t *r, const mm_sim_cfg_t *cfg, double secs, double *w, double *c, bool *fallen)
{
  static mm_sim_t sim;
  int rc = mm_sim_create(&sim, r, NULL, cfg, NULL);
  if (rc < 0) { mm_sim_destroy(&sim); return rc; }
  double w0 = mm_bench_now_s(), c0 = mm_bench_process_cpu_s();
  int ticks = (int)(secs * 30);
  for (int k = 1; k <= ticks; k++) {
    double q[MM_MAX_DOF] = {0};
    for (int d = 0; d < r->n_dof; d++) {
      /* Humanoids wave arms and head, legs hold still (so they stay up). */
      const char *nm = mm_robot_dof_name(r, d);
      bool leg = strcasestr(nm, "hip") || strcasestr(nm, "knee") || strcasestr(nm, "ankle");
      q[d] = (r->fixed_base || !leg) ? 0.3 * sin(2 * M_PI * 0.5 * k / 30.0 + d) : 0.0;
    }
    mm_sim_set_targets(&sim, q);
    mm_sim_step_to(&sim, k / 30.0);
  }
  *w = mm_bench_now_s() - w0;
  *c = mm_bench_process_cpu_s() - c0;
  *fallen = mm_sim_state(&sim)->fallen;
  mm_sim_destroy(&sim);
  return 0;
}

/* Baseline: the platform notes' 3-body hinge chain with motors and ground contact. */
static double baseline_chain(int steps)
{
  dWorldID w = dWorldCreate();
  dSpaceID sp = dSimpleSpaceCreate(NULL);
  dJointGroupID cg = dJointGroupCreate(0);
  dCreatePlane(sp, 0, 0, 1, 0);
  dWorldSetGravity(w, 0, 0, -9.81);
  dBodyID b[3];
  dJointID j[2];
  for (int i = 0; i < 3; i++) {
    b[i] = dBodyCreate(w);
    dMass m;
    dMassSetBoxTotal(&m, 0.5, 0.1, 0.1, 0.3);
    dBodySetMass(b[i], &m);
    dBodySetPosition(b[i], 0, 0, 0.16 + 0.3 * i);
    dGeomID g = dCreateBox(sp, 0.1, 0.1, 0.3);
    dGeomSetBody(g, b[i]);
  }
  for (int i = 0; i < 2; i++) {
    j[i] = dJointCreateHinge(w, 0);
    dJointAttach(j[i], b[i + 1], b[i]);
    dJointSetHingeAnchor(j[i], 0, 0, 0.31 + 0.3 * i);
    dJointSetHingeAxis(j[i], 0, 1, 0);
  }
  double t0 = mm_bench_now_s();
  for (int k = 0; k < steps; k++) {
    for (int i = 0; i < 2; i++) {
      dJointSetHingeParam(j[i], dParamVel, -10 * dJointGetHingeAngle(j[i]));
      dJointSetHingeParam(j[i], dParamFMax, 20);
    }
    dJointGroupEmpty(cg);
    dGeomID g0 = dBodyGetFirstGeom(b[0]);
    dContactGeom c[4];
    for (int gi = 0; gi < dSpaceGetNumGeoms(sp); gi++) {
      dGeomID other = dSpaceGetGeom(sp, gi);
      if (dGeomGetClass(other) != dPlaneClass) continue;
      int n = dCollide(g0, other, 4, c, sizeof c[0]);
      for (int i = 0; i < n; i++) {
        dContact ct;
        memset(&ct, 0, sizeof ct);
        ct.surface.mode = dContactApprox1;
        ct.surface.mu = 1.0;
        ct.geom = c[i];
        dJointAttach(dJointCreateContact(w, cg, &ct), b[0], 0);
      }
    }
    dWorldStep(w, 0.001);
  }
  double el = mm_bench_now_s() - t0;
  dJointGroupDestroy(cg);
  dSpaceDestroy(sp);
  dWorldDestroy(w);
  return steps / el;
}

/* The RGB-D bench scene: the robot, floor and the skeleton as capsules. */
static void draw_frame_scene(mm_render_t *rd, void *user)
{
  const mm_frame_t *f = user;
  mm_draw_floor(rd, 10, 0);
  if (f->robot) mm_draw_robot(rd, f->robot, f->link_p, f->link_q, MM_MASK_ROBOT);
  if (f->have_skel) mm_draw_skeleton(rd, &f->skel, mm_v3(0, 0.5, 0), 0.4);
}

static void usage(FILE *f)
{
  fprintf(f, "usage: mimic bench-sim [--seconds S] [--frames N] [--robots a,b,c] [--iters N] [--json]\n"
             "Sim real-time factor at 1 kHz physics under 30 Hz commands (per robot),\n"
             "render fps at 640x480 with colour readback, RGB-D capture fps (colour, depth,\n"
             "mask), and baselines from the same run.\n");
}

MM_CMD(bench_sim, "benchmark: sim real-time factor per robot, render fps at 640x480")
{
  double secs = 5.0;
  int frames = 300, iters = -1;
  bool json = false;
  char robots[256] = "robovie_x,nao_h25,comau_smart5_six";
  static const struct option lo[] = {{"seconds", 1, 0, 's'}, {"frames", 1, 0, 'f'}, {"robots", 1, 0, 'r'},
                                     {"iters", 1, 0, 'i'}, {"json", 0, 0, 'j'}, {"help", 0, 0, 'h'}, {0, 0, 0, 0}};
  int o;
  optind = 1;
  while ((o = getopt_long(argc, argv, "", lo, NULL)) != -1) {
    switch (o) {
    case 's': secs = atof(optarg); break;
    case 'f': frames = atoi(optarg); break;
    case 'r': snprintf(robots, sizeof robots, "%s", optarg); break;
    case 'i': iters = atoi(optarg); break;
    case 'j': json = true; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (!(secs > 0 && secs <= 600) || frames < 1 || frames > 100000) { usage(stderr); return 2; }
  json_t *out = json_object();
  json_t *jr = json_object();
  mm_sim_cfg_t cfg;
  mm_sim_defaults(&cfg);
  if (iters >= 0) cfg.solver_iters = iters;
  dInitODE2(0);
  double base = baseline_chain(20000);
  json_object_set_new(out, "baseline_chain3_steps_per_s", json_real(base));
  json_object_set_new(out, "physics_hz", json_real(1.0 / cfg.dt));
  json_object_set_new(out, "solver_iters", json_integer(cfg.solver_iters));
  static mm_robot_t r;
  int fail = 0;
  char *save = NULL;
  for (char *name = strtok_r(robots, ",", &save); name; name = strtok_r(NULL, ",", &save)) {
    if (mm_simcmd_load_robot("mimic bench-sim", name, &r) < 0) { fail = 1; continue; }
    double w, c;
    bool fallen;
    if (run_robot(&r, &cfg, secs, &w, &c, &fallen) < 0) { fail = 1; continue; }
    json_t *e = json_object();
    json_object_set_new(e, "dof", json_integer(r.n_dof));
    json_object_set_new(e, "links", json_integer(r.n_links));
    json_object_set_new(e, "sim_seconds", json_real(secs));
    json_object_set_new(e, "rtf_wall", json_real(secs / w));
    json_object_set_new(e, "rtf_cpu", json_real(secs / c));
    json_object_set_new(e, "us_per_step_wall", json_real(w / (secs / cfg.dt) * 1e6));
    json_object_set_new(e, "fallen", json_boolean(fallen));
    json_object_set_new(jr, r.name, e);
    if (!json) printf("%-20s %2d dof: real-time factor %6.1fx wall (%6.1fx cpu), %5.1f us/step%s\n", r.name, r.n_dof,
                      secs / w, secs / c, w / (secs / cfg.dt) * 1e6, fallen ? "  (fell!)" : "");
  }
  json_object_set_new(out, "robots", jr);

  /* Render: the status frame of a standing Robovie-X (if it loaded) with a person. */
  static mm_render_t rd;
  if (mm_render_init(&rd, 640, 480) < 0) {
    fprintf(stderr, "mimic bench-sim: OSMesa context failed\n");
    fail = 1;
  } else {
    static mm_frame_t fr;
    static mm_sim_t sim;
    memset(&fr, 0, sizeof fr);
    if (mm_simcmd_load_robot("mimic bench-sim", "robovie_x", &r) == 0 && mm_sim_create(&sim, &r, NULL, NULL, NULL) == 0) {
      fr.robot = &r;
      mm_sim_link_poses(&sim, fr.link_p, fr.link_q);
      fr.have_com = true;
      fr.com = mm_sim_state(&sim)->com;
    }
    mm_sim_destroy(&sim);
    fr.have_skel = true;
    for (int j = 0; j < MM_J_COUNT; j++) {
      double y = 1.6 - 0.1 * j;
      fr.skel.pos[j] = mm_v3((j % 2 ? 0.2 : -0.2) * (j > 2), y, 2.5);
      fr.skel.conf[j] = 1;
    }
    mm_intrinsics_t in;
    mm_intrinsics_kinect(&in, 640, 480);
    mm_cam_pose_t pose = mm_cam_look_at(mm_v3(1, 0, 1), mm_v3(0, 0, 0.5), mm_v3(0, 0, 1));
    /* Baseline: clear + colour readback only. */
    double t0 = mm_bench_now_s();
    for (int k = 0; k < frames; k++) { mm_render_begin(&rd, &in, &pose, MM_PASS_COLOR); mm_render_read(&rd, false); }
    double t_clear = mm_bench_now_s() - t0;
    t0 = mm_bench_now_s();
    for (int k = 0; k < frames; k++) mm_render_frame(&rd, &fr);
    double t_frame = mm_bench_now_s() - t0;
    t0 = mm_bench_now_s();
    for (int k = 0; k < frames; k++) {
      mm_render_begin(&rd, &in, &pose, MM_PASS_COLOR);
      mm_render_read(&rd, true);
    }
    double t_depth = mm_bench_now_s() - t0;
    static mm_rgbd_t cam;
    int n_rgbd = frames / 3 > 0 ? frames / 3 : 1;
    double t_rgbd = 0;
    if (mm_rgbd_init(&cam, &in) == 0) {
      mm_rgbd_sensor_kinect(&cam.sensor);
      cam.pose = pose;
      t0 = mm_bench_now_s();
      for (int k = 0; k < n_rgbd; k++) mm_rgbd_capture(&cam, &rd, draw_frame_scene, &fr);
      t_rgbd = mm_bench_now_s() - t0;
      mm_rgbd_free(&cam);
      json_object_set_new(out, "rgbd_capture_fps", json_real(n_rgbd / t_rgbd));
    }
    json_object_set_new(out, "render_w", json_integer(640));
    json_object_set_new(out, "render_h", json_integer(480));
    json_object_set_new(out, "render_frame_fps", json_real(frames / t_frame));
    json_object_set_new(out, "baseline_clear_readback_fps", json_real(frames / t_clear));
    json_object_set_new(out, "clear_readback_depth_fps", json_real(frames / t_depth));
    if (!json)
      printf("render 640x480 status frame with readback: %6.1f fps (clear+readback baseline %6.1f fps; +depth %6.1f fps)\n"
             "rgbd capture (colour+depth+mask+sensor model): %6.1f fps\n",
             frames / t_frame, frames / t_clear, frames / t_depth, t_rgbd > 0 ? n_rgbd / t_rgbd : 0.0);
    mm_render_free(&rd);
  }
  if (!json) printf("baseline: ODE 3-body chain %.0f steps/s\n", base);
  char *s = json_dumps(out, JSON_COMPACT | JSON_REAL_PRECISION(6));
  if (json) printf("%s\n", s);
  free(s);
  json_decref(out);
  return fail;
}
