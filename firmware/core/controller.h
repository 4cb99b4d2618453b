/* Controller protocol on the PC link: Dynamixel Protocol 1.0 framing, with this controller answering at
 * CT_CONTROLLER_ID over the control table of control_table.h. PING, READ and WRITE work as on a servo,
 * so the Protocol 1.0 client of the dynamixel-sdk package talks to it unchanged; broadcast requests are
 * acted on without a reply, as the protocol says.
 *
 * The controller knows the app only through app_command.h: a READ encodes the app's status snapshot, a
 * WRITE decodes into an app command, which the app carries out before the reply goes back. The app
 * drives it once per tick:
 *
 *   if (controller_receive(c)) {
 *     fill status;
 *     while (controller_poll(c, &status, &command)) {
 *       done = carry out command; fill status;
 *       if (!controller_answer(c, done)) break;
 *     }
 *   }
 *
 * One tick handles every request that has arrived, up to and including an accepted WRITE of CT_COMMAND:
 * the tick acts on that command before the next request is answered, so a READ sent after the command's
 * reply sees its effect (a STOP reads back as STOPPING). */
#ifndef GAIT_FIRMWARE_CONTROLLER_H
#define GAIT_FIRMWARE_CONTROLLER_H

#include <stdbool.h>
#include <stdint.h>

#include "app_command.h"
#include "control_table.h"
#include "gait/dxl.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A gap longer than this between two bytes drops a partial packet, as a Dynamixel servo does. */
#define CONTROLLER_BYTE_GAP_US 100000u
#define CONTROLLER_REPLY_BYTES_MAX (DXL_OVERHEAD_BYTES + CT_BYTES)
#define CONTROLLER_RX_CHUNK_BYTES 32u

typedef struct {
  dxl_parser_t parser;
  uint32_t last_byte_us;
  uint32_t packets;         /* packets addressed to this controller (or broadcast) */
  uint32_t bad_packets;     /* bad checksum or length */
  uint32_t replies_dropped; /* replies the PC queue had no room for */
  /* The command controller_poll returned last: sent by broadcast (so no reply), and a WRITE of
   * CT_COMMAND (so, once done, the tick acts on it before the next request). */
  bool command_broadcast;
  bool command_ends_poll;
  uint8_t table[CT_BYTES];  /* snapshot for READ */
  uint8_t reply[CONTROLLER_REPLY_BYTES_MAX];
  uint8_t rx[CONTROLLER_RX_CHUNK_BYTES]; /* bytes received from the PC; those after a command wait here */
  uint8_t rx_length, rx_next;            /* rx[rx_next..rx_length) is still to be parsed */
} controller_t;

void controller_init(controller_t *controller);
/* True if bytes from the PC wait to be handled: those left behind a command last tick, or a new chunk
 * (taken from the board now). */
bool controller_receive(controller_t *controller);
/* Handles the requests received, answering PING, READ (from *status) and refused WRITEs itself, up to
 * the next WRITE that asks something of the app: returns true with it in *command, which the app
 * carries out and then answers with controller_answer. False once every byte received is handled. */
bool controller_poll(controller_t *controller, const app_status_t *status, app_command_t *command);
/* Replies to the command controller_poll returned: done, or refused (a Range error). Returns true if
 * the poll may go on this tick, false after an accepted WRITE of CT_COMMAND: the requests behind it
 * wait for the next tick, so that the tick acts on the command first. */
bool controller_answer(controller_t *controller, bool done);
/* Packets addressed to this controller (or broadcast) since boot. */
uint32_t controller_packets(const controller_t *controller);
/* Fills table (CT_BYTES) with the control table for *status as it stands now. */
void controller_snapshot(const controller_t *controller, const app_status_t *status, uint8_t *table);

#ifdef __cplusplus
}
#endif
#endif
