/* Controller protocol on the PC link: Dynamixel Protocol 1.0 framing, with this controller answering at
 * CT_CONTROLLER_ID over the control table of control_table.h. PING, READ and WRITE work as on a servo,
 * so the Protocol 1.0 client of the dynamixel-sdk package talks to it unchanged; broadcast requests are
 * acted on without a reply, as the protocol says. One tick handles every request that has arrived, up to
 * and including a WRITE of CT_COMMAND: the tick acts on the command before the next request is answered,
 * so a READ sent after the command's reply sees its effect (a STOP reads back as STOPPING). */
#ifndef GAIT_FIRMWARE_CONTROLLER_H
#define GAIT_FIRMWARE_CONTROLLER_H

#include <stdbool.h>
#include <stdint.h>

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
  uint8_t table[CT_BYTES];  /* snapshot for READ */
  uint8_t reply[CONTROLLER_REPLY_BYTES_MAX];
  uint8_t rx[CONTROLLER_RX_CHUNK_BYTES]; /* bytes received from the PC; those after a command wait here */
  uint8_t rx_length, rx_next;            /* rx[rx_next..rx_length) is still to be parsed */
} controller_t;

struct app;

void controller_init(controller_t *controller);
/* Reads what the PC sent since the last tick and answers each complete request. WRITE of CT_COMMAND
 * turns into app_request_walk / app_request_stop / ..., acted on in the same tick; the requests after
 * it wait for the next tick. */
void controller_poll(controller_t *controller, struct app *app);
/* Fills table (CT_BYTES) with the control table as it stands now. */
void controller_snapshot(const struct app *app, uint8_t *table);

#ifdef __cplusplus
}
#endif
#endif
