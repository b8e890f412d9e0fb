/* mm_cmd: one `mimic SUBCOMMAND` per file. Define it with
 *   MM_CMD(name, "one-line help") { ... return exit_code; }
 * at the start of a line; the build collects these into the command table.
 * Commands that evaluate something take --json and print one JSON object as
 * their last stdout line. Exit codes: 0 ok, 1 failure, 2 usage error. */
#ifndef MM_CMD_H
#define MM_CMD_H

#define MM_CMD(name, help) int mm_cmd_##name(int argc, char **argv)

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

/* buf = $MM_DATA/rel, or ../shared/data/rel without MM_DATA: where the
 * commands find the real recordings by default. Returns buf. */
static inline const char *mm_cmd_data_path(char *buf, size_t n, const char *rel)
{
  const char *d = getenv("MM_DATA");
  snprintf(buf, n, "%s/%s", d ? d : "../shared/data", rel);
  return buf;
}

#endif
