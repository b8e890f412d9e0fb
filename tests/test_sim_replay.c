/* test_sim_replay: real UTKinect recordings through the loop's own stage
 * chain (eq. 3.15 smoothing, retarget, clamp, speed, balance, collide) into
 * the `sim` driver at 30 Hz: the same recording gives a bit-identical sim
 * trace twice; the NAO (arms retargeted, legs held) stays up through waving,
 * clapping and picking up. For the Robovie-X, the falls with the balance
 * stage's legs (sec. 3.2.3) and with plainly copied legs are printed side by
 * side, not asserted: whether copied legs fall depends on the pose, and the
 * balance tests (test_balance_sim) assert the stage itself. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "mm_chain.h"
#include "mm_drv_sim.h"
#include "mm_error.h"
#include "mm_rec.h"
#include "mm_stage_smooth.h"
#include "mm_urdf.h"

static mm_robot_t bot;
static mm_chain_t chain;
static mm_stage_smooth_t smooth;
static mm_drv_t drv;
static mm_rec_t rec;
static mm_tick_t tick;

typedef struct {
  uint64_t hash;
  bool fallen;
  int commands;
  double max_tilt, min_cop_margin;
} replay_t;

static void replay(const char *kind, const char *file, const char *segment, bool balance, replay_t *out)
{
  char path[1024], err[256];
  const char *data = getenv("MM_DATA");
  snprintf(path, sizeof path, "%s/utkinect/joints/%s", data ? data : "../shared/data", file);
  mm_rec_opts_t ro;
  memset(&ro, 0, sizeof ro);
  ro.segment = segment;
  if (mm_rec_load(path, MM_FMT_UTK, &ro, &rec, err, sizeof err) < 0) fail_msg("%s", err);
  mm_chain_cfg_t cfg;
  mm_chain_defaults(&cfg);
  /* Balance off: no commanded pose is ever refused for its margin. */
  if (!balance) cfg.safety.margin_min = -1e9;
  assert_int_equal(mm_chain_init(&chain, kind, &bot, &cfg), 0);
  assert_int_equal(mm_stage_smooth_init(&smooth, MM_SMOOTH_EQ315), 0);
  assert_int_equal(mm_drv_init(&drv, &bot, 0), 0);
  if (mm_drv_open_spec(&drv, "sim") < 0) fail_msg("%s", drv.errmsg);
  mm_sim_t *sim = mm_drv_sim_get(&drv);
  memset(out, 0, sizeof *out);
  int64_t ctr[MM_STAGE_MAX_COUNTERS] = {0};
  mm_drv_state_t ms;
  for (int i = 0; i < rec.n_frames; i++) {
    memset(&tick, 0, sizeof tick);
    tick.tick = i;
    tick.mode = 1;   /* MODE_MIMIC */
    tick.have_skel = tick.skel_fresh = true;
    tick.skel = rec.frames[i];
    tick.n_dof = bot.n_dof;
    mm_stage_smooth_ops.update(&smooth, &tick, ctr);
    mm_chain_run(&chain, &tick);
    if (tick.cmd_valid) { drv.ops->write(&drv, tick.q, NULL); out->commands++; }
    drv.ops->read(&drv, &ms);
    const mm_sim_state_t *s = mm_sim_state(sim);
    out->hash = mm_sim_state_hash(s, out->hash);
    if (s->tilt > out->max_tilt) out->max_tilt = s->tilt;
    out->fallen |= s->fallen;
  }
  mm_drv_close(&drv);
  mm_rec_free(&rec);
}

static void load_model(const char *file)
{
  char err[MM_URDF_ERRLEN], path[256];
  snprintf(path, sizeof path, "models/%s", file);
  if (mm_urdf_load_file(path, &bot, err, sizeof err) < 0) fail_msg("%s", err);
}

static void test_determinism_recording(void **st)
{
  (void)st;
  load_model("robovie_x.urdf");
  replay_t a, b, c;
  replay("robovie", "joints_s01_e01.txt", "pickUp", true, &a);
  replay("robovie", "joints_s01_e01.txt", "pickUp", true, &b);
  replay("robovie", "joints_s02_e01.txt", "pickUp", true, &c);
  print_message("s01_e01 pickUp: %d commands, hash %016llx / %016llx; s02_e01 %016llx\n", a.commands,
                (unsigned long long)a.hash, (unsigned long long)b.hash, (unsigned long long)c.hash);
  assert_true(a.commands > 10);
  assert_true(a.hash == b.hash);
  assert_true(a.hash != c.hash);
}

static void test_nao_stays_up(void **st)
{
  (void)st;
  load_model("nao_h25.urdf");
  static const char *const files[] = {"joints_s01_e01.txt", "joints_s02_e01.txt", "joints_s03_e01.txt"};
  static const char *const segs[] = {"waveHands", "clapHands", "pickUp"};
  for (size_t f = 0; f < 3; f++)
    for (size_t g = 0; g < 3; g++) {
      replay_t r;
      replay("nao", files[f], segs[g], true, &r);
      print_message("nao %s %-9s: %d commands, fallen %d, max tilt %.3f\n", files[f], segs[g], r.commands, r.fallen, r.max_tilt);
      assert_true(r.commands > 10);
      assert_false(r.fallen);
    }
}

static void test_robovie_legs_report(void **st)
{
  (void)st;
  load_model("robovie_x.urdf");
  int falls_on = 0, falls_off = 0;
  static const char *const segs[] = {"pickUp", "sitDown"};
  for (size_t g = 0; g < 2; g++) {
    replay_t on, off;
    replay("robovie", "joints_s01_e01.txt", segs[g], true, &on);
    replay("robovie", "joints_s01_e01.txt", segs[g], false, &off);
    falls_on += on.fallen;
    falls_off += off.fallen;
    assert_true(on.commands > 10 && off.commands > 10);
  }
  print_message("robovie s01_e01 pickUp+sitDown: %d falls with balance (sec. 3.2.3 legs), %d without (copied legs)\n",
                falls_on, falls_off);
}

int main(void)
{
  const struct CMUnitTest tests[] = {
    cmocka_unit_test(test_determinism_recording),
    cmocka_unit_test(test_nao_stays_up),
    cmocka_unit_test(test_robovie_legs_report),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
