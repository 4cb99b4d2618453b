/* gaitfw-posix: the CM-530 firmware core as a host process. Its Dynamixel port and PC port are file
 * descriptors (normally pseudo-terminals), its flash bank is a table file. */
#define _DEFAULT_SOURCE /* cfmakeraw, cfsetspeed */

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include "bioloid.h"
#include "board_posix.h"
#include "fw.h"
#include "gait/table.h"

#define PROGRAM "gaitfw-posix"
#define EXIT_USAGE 2
/* How long a write may wait for the other end of a port to drain before the bytes are dropped. */
#define WRITE_TIMEOUT_MS 1000

typedef struct {
  const char *path;
  int fd;
  bool can_read;         /* false for a capture file */
  unsigned long dropped; /* bytes the other end never took */
} fd_port_t;

static void usage(FILE *out) {
  fprintf(out,
          "usage: " PROGRAM " --table FILE [--dxl PATH | --dxl-fd N] [--pc PATH | --pc-fd N] [--ticks N]\n"
          "                    [--realtime] [--no-autostart] [--servo-poll] [--quiet]\n"
          "Runs the CM-530 firmware core (table player, app state machine, controller protocol) as a host\n"
          "process.\n"
          "  --table FILE    gait table image standing in for the flash bank (required)\n"
          "  --dxl PATH      Dynamixel bus: a pseudo-terminal or serial device, opened read-write;\n"
          "                  a path that is a regular file or does not exist captures the packets\n"
          "  --dxl-fd N      Dynamixel bus on inherited file descriptor N (e.g. a pty master)\n"
          "  --pc PATH       PC link (controller protocol, ID 200), likewise; optional\n"
          "  --pc-fd N       PC link on inherited file descriptor N\n"
          "  --ticks N       stop after N control ticks; time is virtual (no sleeping) unless --realtime\n"
          "  --realtime      tick at the table's rate on the wall clock (the default without --ticks)\n"
          "  --no-autostart  stay READY until a WALK command on the PC link (default: walk after boot)\n"
          "  --servo-poll    poll the servos' status as the CM-530 does (one READ per tick): servos that\n"
          "                  do not answer make the robot fall back. Off by default, for capture files\n"
          "                  and buses without servos; use it against gait-simbus\n"
          "  --quiet         no summary line on exit\n"
          "Without --ticks it runs until SIGINT or SIGTERM.\n");
}

static void tx_fd(void *ctx, const uint8_t *bytes, size_t length) {
  fd_port_t *port = ctx;
  while (length > 0) {
    ssize_t n = write(port->fd, bytes, length);
    if (n > 0) {
      bytes += n;
      length -= (size_t)n;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) {
      struct pollfd pfd = {.fd = port->fd, .events = POLLOUT};
      if (poll(&pfd, 1, WRITE_TIMEOUT_MS) > 0) continue;
    }
    port->dropped += length; /* nobody is reading, or the other end went away */
    return;
  }
}

static size_t rx_fd(void *ctx, uint8_t *out, size_t capacity) {
  fd_port_t *port = ctx;
  if (!port->can_read) return 0;
  ssize_t n;
  do n = read(port->fd, out, capacity);
  while (n < 0 && errno == EINTR);
  /* EAGAIN: nothing waiting; EIO: a pseudo-terminal whose other side is closed. Both mean no bytes. */
  return n > 0 ? (size_t)n : 0u;
}

static bool open_port(fd_port_t *port, const char *path, speed_t speed) {
  port->path = path;
  port->can_read = true;
  port->fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (port->fd < 0 && errno == ENOENT) port->fd = open(path, O_RDWR | O_CREAT | O_NONBLOCK, 0644);
  if (port->fd < 0) {
    fprintf(stderr, PROGRAM ": %s: cannot open: %s\n", path, strerror(errno));
    return false;
  }
  struct stat st;
  if (fstat(port->fd, &st) == 0 && S_ISREG(st.st_mode)) {
    /* A capture file: start it empty and never read our own output back as received bytes. */
    if (ftruncate(port->fd, 0) != 0) {
      fprintf(stderr, PROGRAM ": %s: cannot truncate: %s\n", path, strerror(errno));
      return false;
    }
    port->can_read = false;
    return true;
  }
  struct termios tio;
  if (isatty(port->fd) && tcgetattr(port->fd, &tio) == 0) {
    /* Raw bytes both ways: no echo, no line discipline, no CR/LF translation. */
    cfmakeraw(&tio);
    cfsetspeed(&tio, speed);
    if (tcsetattr(port->fd, TCSANOW, &tio) != 0) {
      fprintf(stderr, PROGRAM ": %s: cannot set raw mode: %s\n", path, strerror(errno));
      return false;
    }
  }
  return true;
}

/* Uses an inherited descriptor; it must be open, and is made non-blocking like an opened path. */
static bool adopt_fd(fd_port_t *port, const char *text, const char *option) {
  char *end = NULL;
  errno = 0;
  long fd = strtol(text, &end, 10);
  int flags = -1;
  if (errno == 0 && end != text && *end == '\0' && fd >= 0 && fd <= INT_MAX) flags = fcntl((int)fd, F_GETFL);
  if (flags < 0 || fcntl((int)fd, F_SETFL, flags | O_NONBLOCK) != 0) {
    fprintf(stderr, PROGRAM ": %s %s: not an open file descriptor\n", option, text);
    return false;
  }
  port->path = option;
  port->fd = (int)fd;
  port->can_read = true;
  return true;
}

/* Reads the table file into the board's flash bank and checks it as the firmware will. */
static bool load_table(const char *path) {
  static uint8_t image[GT_TABLE_BYTES_MAX + 1u]; /* one more byte, to tell "too large" from "full" */
  FILE *file = fopen(path, "rb");
  if (file == NULL) {
    fprintf(stderr, PROGRAM ": %s: cannot open: %s\n", path, strerror(errno));
    return false;
  }
  size_t bytes = fread(image, 1, sizeof image, file);
  bool failed = ferror(file) != 0;
  fclose(file);
  if (failed) {
    fprintf(stderr, PROGRAM ": %s: cannot read\n", path);
    return false;
  }
  if (bytes > GT_TABLE_BYTES_MAX) {
    fprintf(stderr, PROGRAM ": %s: larger than a flash bank (%u bytes)\n", path, (unsigned)GT_TABLE_BYTES_MAX);
    return false;
  }
  gt_table_t table;
  gt_status_t status = gt_table_open(&table, image, bytes);
  if (status != GT_OK) {
    fprintf(stderr, PROGRAM ": %s: %s\n", path, gt_status_text(status));
    return false;
  }
  return board_posix_set_table(image, bytes);
}

static void on_signal(int signo) {
  (void)signo;
  board_posix_stop();
}

static bool parse_ticks(const char *text, uint32_t *ticks) {
  char *end = NULL;
  errno = 0;
  unsigned long value = strtoul(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || text[0] == '-' || value == 0 || value > UINT32_MAX) return false;
  *ticks = (uint32_t)value;
  return true;
}

int main(int argc, char **argv) {
  const char *table_path = NULL, *dxl_path = NULL, *pc_path = NULL, *dxl_fd = NULL, *pc_fd = NULL;
  uint32_t ticks = 0;
  bool realtime = false, quiet = false, autostart = true, servo_poll = false;
  for (int i = 1; i < argc; ++i) {
    const char *arg = argv[i];
    bool has_value = i + 1 < argc;
    if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
      usage(stdout);
      return 0;
    } else if (strcmp(arg, "--table") == 0 && has_value) {
      table_path = argv[++i];
    } else if (strcmp(arg, "--dxl") == 0 && has_value) {
      dxl_path = argv[++i];
    } else if (strcmp(arg, "--pc") == 0 && has_value) {
      pc_path = argv[++i];
    } else if (strcmp(arg, "--dxl-fd") == 0 && has_value) {
      dxl_fd = argv[++i];
    } else if (strcmp(arg, "--pc-fd") == 0 && has_value) {
      pc_fd = argv[++i];
    } else if (strcmp(arg, "--no-autostart") == 0) {
      autostart = false;
    } else if (strcmp(arg, "--ticks") == 0 && has_value) {
      if (!parse_ticks(argv[++i], &ticks)) {
        fprintf(stderr, PROGRAM ": --ticks needs a positive whole number, not '%s'\n", argv[i]);
        return EXIT_USAGE;
      }
    } else if (strcmp(arg, "--realtime") == 0) {
      realtime = true;
    } else if (strcmp(arg, "--servo-poll") == 0) {
      servo_poll = true;
    } else if (strcmp(arg, "--quiet") == 0) {
      quiet = true;
    } else {
      fprintf(stderr, PROGRAM ": unknown or incomplete option '%s' (see --help)\n", arg);
      return EXIT_USAGE;
    }
  }
  if (table_path == NULL) {
    fprintf(stderr, PROGRAM ": --table FILE is required (see --help)\n");
    return EXIT_USAGE;
  }
  if ((dxl_path != NULL && dxl_fd != NULL) || (pc_path != NULL && pc_fd != NULL)) {
    fprintf(stderr, PROGRAM ": give a port either as a PATH or as an fd, not both\n");
    return EXIT_USAGE;
  }

  board_posix_reset();
  if (!load_table(table_path)) return EXIT_USAGE;
  static fd_port_t dxl = {.fd = -1}, pc = {.fd = -1};
  if (dxl_path != NULL && !open_port(&dxl, dxl_path, B1000000)) return EXIT_USAGE;
  if (dxl_fd != NULL && !adopt_fd(&dxl, dxl_fd, "--dxl-fd")) return EXIT_USAGE;
  if (pc_path != NULL && !open_port(&pc, pc_path, B57600)) return EXIT_USAGE;
  if (pc_fd != NULL && !adopt_fd(&pc, pc_fd, "--pc-fd")) return EXIT_USAGE;
  if (dxl.fd >= 0) board_posix_set_dxl_hooks(tx_fd, rx_fd, &dxl);
  if (pc.fd >= 0) board_posix_set_pc_hooks(tx_fd, rx_fd, &pc);
  board_posix_set_tick_limit(ticks);
  board_posix_set_realtime(realtime || ticks == 0);

  struct sigaction action;
  memset(&action, 0, sizeof action);
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, NULL);
  sigaction(SIGTERM, &action, NULL);
  signal(SIGPIPE, SIG_IGN);

  static app_t app;
  /* A host process has no gyro: calibration is skipped, and the robot walks without balance. */
  const app_config_t config = {
      .autostart = autostart, .gyro_samples = 0, .servo_poll = servo_poll, .robot = bioloid_robot};
  fw_run(&app, &config);

  unsigned long dropped = dxl.dropped + pc.dropped;
  if (!quiet)
    fprintf(stderr, PROGRAM ": %lu ticks (%lu missed), %lu frames, state %s, faults 0x%lx, dropped %lu bytes\n",
            (unsigned long)app.stats.ticks, (unsigned long)app.stats.missed_ticks, (unsigned long)app.stats.frames,
            app_state_name(app.state), (unsigned long)app.faults, dropped);
  if (dxl.fd >= 0) close(dxl.fd);
  if (pc.fd >= 0) close(pc.fd);
  return dropped == 0 && app.state != APP_STATE_SAFE ? 0 : 1;
}
