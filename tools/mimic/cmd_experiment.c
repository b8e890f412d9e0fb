/* mimic experiment box-push | basket: the thesis' two learning experiments
 * (s.4.5 and s.4.9) in the ODE simulation with real human demonstrations.
 * Prints a table, or with --json one JSON object as the last line.
 * docs/experiments.md describes both set-ups and every choice. */
#include <getopt.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "mm_cmd.h"
#include "mm_error.h"
#include "mm_exp_basket.h"
#include "mm_exp_box.h"

static void usage(FILE *f)
{
  fprintf(f,
          "usage: mimic experiment box-push [--json] [--plot OUT.png] [--seed S] [--reps N] [--T N]\n"
          "                                 [--data DIR] [--labels FILE] [-v]\n"
          "       mimic experiment basket [--json] [--plot OUT.png] [--seed S] [--demos DIR]\n"
          "                               [--update refit|merge] [--gens N] [--rate HZ] [--release RAD]\n"
          "                               [--eps-scale S] [-v]\n"
          "box-push: UTKinect push segments -> Comau axes 1-3 -> GMM/GMR -> 25 simulated pushes.\n"
          "basket:   SPL free throws -> NAO RShoulderPitch -> scored/missed in the sim ->\n"
          "          15 DMM generations per group against one GMM/GMR throw.\n"
          "DIR defaults: $MM_DATA/utkinect/joints, $MM_DATA/spl_freethrow.\n");
}

static void print_json(json_t *j)
{
  char *s = json_dumps(j, JSON_COMPACT | JSON_REAL_PRECISION(10));
  printf("%s\n", s);
  free(s);
  json_decref(j);
}

static int box_push(int argc, char **argv)
{
  mm_exp_box_cfg_t c;
  mm_exp_box_defaults(&c);
  bool json = false;
  char dir[4096];
  c.joints_dir = mm_cmd_data_path(dir, sizeof dir, "utkinect/joints");
  static const struct option lo[] = {{"json", 0, 0, 'j'}, {"plot", 1, 0, 'p'}, {"seed", 1, 0, 's'},
                                     {"reps", 1, 0, 'r'}, {"T", 1, 0, 'T'},   {"data", 1, 0, 'd'},
                                     {"labels", 1, 0, 'l'}, {"help", 0, 0, 'h'}, {0, 0, 0, 0}};
  int o;
  optind = 1;
  while ((o = getopt_long(argc, argv, "v", lo, NULL)) != -1) {
    switch (o) {
    case 'j': json = true; break;
    case 'p': c.plot = optarg; break;
    case 's': c.seed = strtoull(optarg, NULL, 10); break;
    case 'r': c.reps = atoi(optarg); break;
    case 'T': c.T = atoi(optarg); break;
    case 'd': c.joints_dir = optarg; break;
    case 'l': c.labels = optarg; break;
    case 'v': c.verbose = 1; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (c.reps < 1 || c.reps > MM_EXP_BOX_MAX_REPS || c.T < 10) { usage(stderr); return 2; }
  mm_exp_box_result_t *r = calloc(1, sizeof *r);
  if (!r) return 1;
  char err[512] = "";
  int rc = mm_exp_box_run(&c, r, err, sizeof err);
  if (rc < 0) {
    fprintf(stderr, "mimic experiment box-push: %s (%s)\n", err, mm_strerror(rc));
    free(r);
    return 1;
  }
  printf("box-push (thesis s.4.5): %d UTKinect push demonstrations -> Comau axes 1-3, T = %d, K = %d (BIC)\n",
         r->n_demos, r->T, r->k);
  printf("reproduction: %d ticks (%.2f s at 30 Hz); box at %.1f deg, %.3f m from axis 1, table %.3f m high\n",
         r->ticks, r->duration_s, r->box_angle * 180 / M_PI, r->box_radius, r->table_h);
  printf("%-6s %12s\n", "rep", "distance cm");
  for (int k = 0; k < r->reps; k++) printf("%-6d %12.3f\n", k + 1, 100 * r->dist[k]);
  printf("covered distance: %.3f +- %.3f cm (min %.3f, max %.3f; nominal %.3f; thesis 45.011 +- 0.402)\n",
         100 * r->mean_m, 100 * r->sd_m, 100 * r->min_m, 100 * r->max_m, 100 * r->nominal_m);
  printf("peak joint acceleration: GMR %.2f rad/s^2, raw demonstrations median %.2f (max %.2f): %.1fx lower\n",
         r->gmr_peak_acc, r->raw_peak_acc_median, r->raw_peak_acc_max, r->acc_ratio);
  if (json) {
    json_t *d = json_array();
    for (int k = 0; k < r->reps; k++) json_array_append_new(d, json_real(r->dist[k]));
    json_t *ga = json_array(), *ra = json_array();
    for (int j = 0; j < 3; j++) {
      json_array_append_new(ga, json_real(r->gmr_peak_acc_j[j]));
      json_array_append_new(ra, json_real(r->raw_peak_acc_median_j[j]));
    }
    print_json(json_pack("{s:s,s:i,s:i,s:i,s:i,s:f,s:f,s:f,s:f,s:f,s:f,s:o,s:f,s:f,s:f,s:f,s:o,s:o,s:f,s:f,s:f,s:I}",
                         "experiment", "box-push", "demos", r->n_demos, "T", r->T, "k", r->k, "ticks", r->ticks,
                         "mean_cm", 100 * r->mean_m, "sd_cm", 100 * r->sd_m, "min_cm", 100 * r->min_m, "max_cm",
                         100 * r->max_m, "nominal_cm", 100 * r->nominal_m, "target_cm", 100 * c.target_m,
                         "distances_m", d, "gmr_peak_acc", r->gmr_peak_acc, "raw_peak_acc_median",
                         r->raw_peak_acc_median, "raw_peak_acc_max", r->raw_peak_acc_max, "acc_ratio", r->acc_ratio,
                         "gmr_peak_acc_axis", ga, "raw_peak_acc_median_axis", ra, "box_angle_rad", r->box_angle,
                         "box_radius_m", r->box_radius, "table_h_m", r->table_h, "seed", (json_int_t)c.seed));
  }
  free(r);
  return 0;
}

static int basket(int argc, char **argv)
{
  mm_exp_basket_cfg_t c;
  mm_exp_basket_defaults(&c);
  bool json = false;
  char dir[4096];
  c.demos_dir = mm_cmd_data_path(dir, sizeof dir, "spl_freethrow");
  static const struct option lo[] = {{"json", 0, 0, 'j'},  {"plot", 1, 0, 'p'}, {"seed", 1, 0, 's'},
                                     {"demos", 1, 0, 'd'}, {"update", 1, 0, 'u'}, {"gens", 1, 0, 'g'},
                                     {"rate", 1, 0, 'R'},  {"release", 1, 0, 'L'}, {"eps-scale", 1, 0, 'E'},
                                     {"help", 0, 0, 'h'},  {0, 0, 0, 0}};
  int o;
  optind = 1;
  while ((o = getopt_long(argc, argv, "v", lo, NULL)) != -1) {
    switch (o) {
    case 'j': json = true; break;
    case 'p': c.plot = optarg; break;
    case 's': c.seed = strtoull(optarg, NULL, 10); break;
    case 'd': c.demos_dir = optarg; break;
    case 'g': c.gens = atoi(optarg); break;
    case 'R': c.rate_hz = atof(optarg); break;
    case 'L': c.release = atof(optarg); break;
    case 'E': c.eps_scale = atof(optarg); break;
    case 'u':
      if (!strcmp(optarg, "merge")) c.update = MM_EXP_UPDATE_MERGE;
      else if (!strcmp(optarg, "refit")) c.update = MM_EXP_UPDATE_REFIT;
      else { usage(stderr); return 2; }
      break;
    case 'v': c.verbose = 1; break;
    case 'h': usage(stdout); return 0;
    default: usage(stderr); return 2;
    }
  }
  if (c.gens < 1 || c.gens > MM_EXP_BASKET_MAX_GENS || !(c.rate_hz >= 5 && c.rate_hz <= 200) ||
      !(c.release > -2 && c.release < 2) || !(c.eps_scale > 0)) {
    usage(stderr);
    return 2;
  }
  mm_exp_basket_result_t *r = calloc(1, sizeof *r);
  if (!r) return 1;
  char err[512] = "";
  int rc = mm_exp_basket_run(&c, r, err, sizeof err);
  if (rc < 0) {
    fprintf(stderr, "mimic experiment basket: %s (%s)\n", err, mm_strerror(rc));
    mm_exp_basket_free(r);
    free(r);
    return 1;
  }
  mm_exp_basket_print(stdout, &c, r);
  if (json) print_json(mm_exp_basket_json(&c, r));
  mm_exp_basket_free(r);
  free(r);
  return 0;
}

MM_CMD(experiment, "the thesis' learning experiments in the sim: box-push (s.4.5), basket (s.4.9)")
{
  if (argc < 2) { usage(stderr); return 2; }
  if (!strcmp(argv[1], "box-push")) return box_push(argc - 1, argv + 1);
  if (!strcmp(argv[1], "basket")) return basket(argc - 1, argv + 1);
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) { usage(stdout); return 0; }
  usage(stderr);
  return 2;
}
