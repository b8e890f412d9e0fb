/* mimic sim-servo: the ODE-simulated robot on the device side of a real
 * servo bus (hardware-in-the-loop). --serial opens a pty, prints its slave
 * path as the first stdout line and answers Dynamixel Protocol 2.0 there;
 * --can IFACE / --can-fd N answer the MIT-Cheetah CAN protocol. The servo
 * emulator (drivers/mm_servo_emu.h) speaks the wire, this file feeds it
 * from the sim, which runs in real time (1 kHz physics stepped to the wall
 * clock between requests). Faults: --drop, --corrupt, --delay-us, --stop
 * (also --stop-after/--resume-after and SIGUSR1 to toggle), --close-after. */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <jansson.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <pty.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>
#include "mm_bench.h"
#include "mm_cmd.h"
#include "mm_servo_emu.h"
#include "mm_sim.h"
#include "mm_simcmd.h"

static volatile sig_atomic_t g_quit, g_toggle_stop;
static void on_quit(int sig) { (void)sig; g_quit = 1; }
static void on_usr1(int sig) { (void)sig; g_toggle_stop = 1; }

typedef struct {
  mm_sim_t sim;
  mm_robot_t robot;
  mm_scene_t scene;
  double target[MM_MAX_DOF];
  int64_t goal_batches;
} ctx_t;

static void cb_goals(void *user, const mm_emu_goal_t *g, int n)
{
  ctx_t *c = user;
  for (int j = 0; j < n && j < c->robot.n_dof; j++)
    if (g[j].set && isfinite(g[j].q)) c->target[j] = g[j].q;
  mm_sim_set_targets(&c->sim, c->target);
  c->goal_batches++;
}

static void cb_present(void *user, double *q, double *qd, double *tau, int n)
{
  ctx_t *c = user;
  const mm_sim_state_t *s = mm_sim_state(&c->sim);
  for (int j = 0; j < n && j < c->robot.n_dof; j++) { q[j] = s->q[j]; qd[j] = s->qd[j]; tau[j] = s->effort[j]; }
}

static void cb_torque(void *user, int j, bool on)
{
  ctx_t *c = user;
  mm_sim_set_joint_torque(&c->sim, j, on);
}

static void usage(FILE *f)
{
  fprintf(f, "usage: mimic sim-servo --robot R (--serial | --can IFACE | --can-fd N) [--map FILE]\n"
             "         [--scene FILE] [--drop F] [--corrupt F] [--delay-us N] [--stop]\n"
             "         [--stop-after S] [--resume-after S] [--close-after S] [--duration S]\n"
             "         [--seed N] [--status-every S] [--json] [--link PATH]\n"
             "         [--faults-from S] [--faults-until S]\n"
             "Serves the simulated robot on a pty (Dynamixel 2.0; slave path printed first)\n"
             "or a CAN socket / inherited socketpair fd (MIT protocol). SIGUSR1 toggles\n"
             "'stop answering'; SIGINT/SIGTERM end it. --json prints counters at the end.\n"
             "--link PATH: a symlink to the pty (a new sim-servo with the same --link takes the\n"
             "name over, so a host reopening PATH finds it). --faults-from/--faults-until S:\n"
             "--drop/--corrupt/--delay-us act only in that window of seconds.\n");
}

static int num(const char *opt, const char *v, double lo, double hi, double *out)
{
  char *end;
  double x = strtod(v, &end);
  if (end == v || *end || !(x >= lo && x <= hi)) {
    fprintf(stderr, "mimic sim-servo: %s %s: expected a number in [%g, %g]\n", opt, v, lo, hi);
    return -1;
  }
  *out = x;
  return 0;
}

static int open_can(const char *ifname)
{
  int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return -1;
  struct ifreq ifr;
  memset(&ifr, 0, sizeof ifr);
  snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
  struct sockaddr_can a;
  memset(&a, 0, sizeof a);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) { close(fd); return -1; }
  a.can_family = AF_CAN;
  a.can_ifindex = ifr.ifr_ifindex;
  can_err_mask_t em = CAN_ERR_MASK;
  setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, sizeof em);
  if (bind(fd, (struct sockaddr *)&a, sizeof a) < 0) { close(fd); return -1; }
  return fd;
}

MM_CMD(sim_servo, "the ODE robot behind a real Dynamixel pty or CAN socket (HIL emulator)")
{
  const char *robot = "robovie", *can_if = NULL, *map_path = NULL, *scene_path = NULL, *link = NULL;
  double faults_from = 0, faults_until = -1;
  int can_fd = -1;
  bool serial = false, json = false, stop = false;
  double drop = 0, corrupt = 0, delay_us = 0, stop_after = -1, resume_after = -1, close_after = -1, duration = -1;
  double seed = 1, status_every = 0;
  static const struct option lo[] = {
    {"robot", 1, 0, 'r'}, {"serial", 0, 0, 'S'}, {"can", 1, 0, 'c'}, {"can-fd", 1, 0, 'F'}, {"map", 1, 0, 'm'},
    {"scene", 1, 0, 'n'}, {"drop", 1, 0, 'd'}, {"corrupt", 1, 0, 'x'}, {"delay-us", 1, 0, 'D'}, {"stop", 0, 0, 's'},
    {"stop-after", 1, 0, 'a'}, {"resume-after", 1, 0, 'R'}, {"close-after", 1, 0, 'C'}, {"duration", 1, 0, 't'},
    {"seed", 1, 0, 'e'}, {"status-every", 1, 0, 'p'}, {"json", 0, 0, 'j'}, {"help", 0, 0, 'h'},
    {"link", 1, 0, 'L'}, {"faults-from", 1, 0, 'f'}, {"faults-until", 1, 0, 'u'}, {0, 0, 0, 0}};
  int o;
  optind = 1;
  while ((o = getopt_long(argc, argv, "", lo, NULL)) != -1) {
    double v;
    int bad = 0;
    switch (o) {
    case 'r': robot = optarg; break;
    case 'S': serial = true; break;
    case 'c': can_if = optarg; break;
    case 'F': bad = num("--can-fd", optarg, 0, 65535, &v); can_fd = (int)v; break;
    case 'm': map_path = optarg; break;
    case 'n': scene_path = optarg; break;
    case 'd': bad = num("--drop", optarg, 0, 1, &drop); break;
    case 'x': bad = num("--corrupt", optarg, 0, 1, &corrupt); break;
    case 'D': bad = num("--delay-us", optarg, 0, 10000000, &delay_us); break;
    case 's': stop = true; break;
    case 'a': bad = num("--stop-after", optarg, 0, 1e6, &stop_after); break;
    case 'R': bad = num("--resume-after", optarg, 0, 1e6, &resume_after); break;
    case 'C': bad = num("--close-after", optarg, 0, 1e6, &close_after); break;
    case 't': bad = num("--duration", optarg, 0, 1e7, &duration); break;
    case 'e': bad = num("--seed", optarg, 0, 1e15, &seed); break;
    case 'p': bad = num("--status-every", optarg, 0, 1e6, &status_every); break;
    case 'j': json = true; break;
    case 'L': link = optarg; break;
    case 'f': bad = num("--faults-from", optarg, 0, 1e6, &faults_from); break;
    case 'u': bad = num("--faults-until", optarg, 0, 1e6, &faults_until); break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
    if (bad) return 2;
  }
  if (optind != argc || (serial + (can_if != NULL) + (can_fd >= 0)) != 1) { usage(stderr); return 2; }
  ctx_t *c = calloc(1, sizeof *c);
  if (!c) return 1;
  int ret = 1, fd = -1, slave = -1;
  if (mm_simcmd_load_robot("mimic sim-servo", robot, &c->robot) < 0) goto out;
  char err[256];
  if (scene_path) {
    mm_scene_init(&c->scene);
    if (mm_scene_load(&c->scene, scene_path, err, sizeof err) < 0) { fprintf(stderr, "mimic sim-servo: %s\n", err); goto out; }
  }
  if (mm_sim_create(&c->sim, &c->robot, scene_path ? &c->scene : NULL, NULL, NULL) < 0) {
    fprintf(stderr, "mimic sim-servo: cannot build the simulation\n");
    goto out;
  }
  memcpy(c->target, c->sim.target, sizeof c->target);
  mm_emu_bus_t bus = serial ? MM_EMU_DXL : MM_EMU_CAN;
  mm_servo_map_t map;
  const mm_servo_defaults_t *def = serial ? &mm_servo_defaults_dxl : &mm_servo_defaults_mit;
  if (map_path) {
    const char *names[MM_MAX_DOF];
    for (int j = 0; j < c->robot.n_dof; j++) names[j] = mm_robot_dof_name(&c->robot, j);
    if (mm_servo_map_load(&map, map_path, names, c->robot.n_dof, def, err, sizeof err) < 0) {
      fprintf(stderr, "mimic sim-servo: %s\n", err);
      goto out;
    }
  } else {
    mm_emu_default_map(&map, bus, c->robot.n_dof);
  }
  static mm_servo_emu_t emu;
  mm_emu_cb_t cb = {cb_goals, cb_present, cb_torque};
  if (mm_emu_init(&emu, bus, &map, &cb, c, (uint64_t)seed) < 0) { fprintf(stderr, "mimic sim-servo: emulator init failed\n"); goto out; }
  /* With a fault window the faults are armed inside the loop. */
  bool windowed = faults_from > 0 || faults_until >= 0;
  emu.faults.drop = windowed ? 0 : drop;
  emu.faults.corrupt = windowed ? 0 : corrupt;
  emu.faults.delay_us = windowed ? 0 : (int)delay_us;
  emu.faults.stop = stop;

  if (serial) {
    char name[256];
    if (mm_emu_pty_open(&fd, &slave, name, sizeof name, link) < 0) { perror("mimic sim-servo: pty"); goto out; }
    /* The slave stays open here too, so the master never reads EIO while
     * the host has not opened (or has closed) the port. */
    printf("%s\n", name);
  } else if (can_if) {
    fd = open_can(can_if);
    if (fd < 0) { fprintf(stderr, "mimic sim-servo: CAN %s: %s\n", can_if, strerror(errno)); goto out; }
    printf("%s\n", can_if);
  } else {
    fd = can_fd;
    if (fcntl(fd, F_GETFL) < 0) { fprintf(stderr, "mimic sim-servo: --can-fd %d is not open\n", fd); goto out; }
    printf("fd %d\n", fd);
  }
  fflush(stdout);
  signal(SIGINT, on_quit);
  signal(SIGTERM, on_quit);
  signal(SIGUSR1, on_usr1);
  signal(SIGPIPE, SIG_IGN);

  double t0 = mm_bench_now_s(), next_status = status_every > 0 ? status_every : -1;
  bool closed = false;
  int io_errors = 0;
  while (!g_quit) {
    double t = mm_bench_now_s() - t0;
    if (duration >= 0 && t >= duration) break;
    if (g_toggle_stop) { g_toggle_stop = 0; emu.faults.stop = !emu.faults.stop; }
    if (stop_after >= 0 && t >= stop_after) { emu.faults.stop = true; stop_after = -1; }
    if (resume_after >= 0 && t >= resume_after) { emu.faults.stop = false; resume_after = -1; }
    if (close_after >= 0 && t >= close_after) { closed = true; break; }
    if (windowed) {
      bool in = t >= faults_from && (faults_until < 0 || t < faults_until);
      emu.faults.drop = in ? drop : 0;
      emu.faults.corrupt = in ? corrupt : 0;
      emu.faults.delay_us = in ? (int)delay_us : 0;
    }
    /* Real time, but at most 3 ms of physics between two looks at the bus,
     * so a request is answered within a few ms even while catching up (a
     * host's cycle timeout is 5 ms by default). */
    double tsim = mm_sim_state(&c->sim)->t;
    mm_sim_step_to(&c->sim, t < tsim + 0.003 ? t : tsim + 0.003);
    int rc = mm_emu_serve_fd(&emu, fd, t > tsim + 0.002 ? 0 : 1);
    if (rc == MM_EIO) {
      io_errors++;
      if (!serial) { fprintf(stderr, "mimic sim-servo: peer closed the CAN socket\n"); break; }
    }
    if (next_status > 0 && t >= next_status) {
      const mm_sim_state_t *s = mm_sim_state(&c->sim);
      fprintf(stderr, "sim-servo t=%.1f requests=%lld replies=%lld dropped=%lld corrupted=%lld fallen=%d tilt=%.3f%s\n", t,
              (long long)emu.cnt.requests, (long long)emu.cnt.replies, (long long)emu.cnt.dropped,
              (long long)emu.cnt.corrupted, s->fallen, s->tilt, emu.faults.stop ? " STOPPED" : "");
      next_status += status_every;
    }
  }
  const mm_sim_state_t *s = mm_sim_state(&c->sim);
  if (json) {
    json_t *j = json_pack("{s:s,s:s,s:f,s:I,s:I,s:I,s:I,s:I,s:I,s:b,s:f,s:b,s:i}", "robot", c->robot.name,
                          "bus", serial ? "dynamixel" : "can", "sim_time", s->t, "requests", (json_int_t)emu.cnt.requests,
                          "replies", (json_int_t)emu.cnt.replies, "dropped", (json_int_t)emu.cnt.dropped,
                          "corrupted", (json_int_t)emu.cnt.corrupted, "ignored", (json_int_t)emu.cnt.ignored,
                          "goal_batches", (json_int_t)c->goal_batches, "fallen", s->fallen, "tilt", s->tilt,
                          "closed", closed, "io_errors", io_errors);
    char *str = json_dumps(j, JSON_COMPACT);
    printf("%s\n", str);
    free(str);
    json_decref(j);
  } else {
    fprintf(stderr, "sim-servo: %.1f s simulated, %lld requests, %lld replies, fallen %d\n", s->t,
            (long long)emu.cnt.requests, (long long)emu.cnt.replies, s->fallen);
  }
  ret = 0;
out:
  if (fd >= 0 && can_fd < 0) close(fd);
  if (slave >= 0) close(slave);
  mm_sim_destroy(&c->sim);
  free(c);
  return ret;
}
