/* Dynamixel Protocol 1.0 packet codec and the AX-12A control table, shared by the firmware, the
 * simulated bus and the host tools. Packet layout (ROBOTIS e-manual, protocol1):
 *   instruction: FF FF ID LEN INST P1..PN CHK     status: FF FF ID LEN ERR P1..PN CHK
 *   LEN = N + 2,  CHK = ~(ID + LEN + INST|ERR + P1 + ... + PN) & 0xFF */
#ifndef GAIT_DXL_H
#define GAIT_DXL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DXL_HEADER_BYTE 0xFFu
#define DXL_BROADCAST_ID 0xFEu
#define DXL_ID_MAX 0xFDu
/* Bytes before the parameters (FF FF ID LEN INST) and after them (CHK). */
#define DXL_PREFIX_BYTES 5u
#define DXL_OVERHEAD_BYTES (DXL_PREFIX_BYTES + 1u)
/* LEN is one byte and counts INST, the parameters and CHK. */
#define DXL_PARAMS_MAX (0xFFu - 2u)
#define DXL_PACKET_BYTES_MAX (DXL_OVERHEAD_BYTES + DXL_PARAMS_MAX)

enum dxl_instruction {
  DXL_INST_PING = 0x01,
  DXL_INST_READ = 0x02,
  DXL_INST_WRITE = 0x03,
  DXL_INST_REG_WRITE = 0x04,
  DXL_INST_ACTION = 0x05,
  DXL_INST_RESET = 0x06,
  DXL_INST_SYNC_WRITE = 0x83,
  DXL_INST_BULK_READ = 0x92,
};

/* Status packet error bits. */
enum dxl_error_bit {
  DXL_ERR_INPUT_VOLTAGE = 1u << 0,
  DXL_ERR_ANGLE_LIMIT = 1u << 1,
  DXL_ERR_OVERHEATING = 1u << 2,
  DXL_ERR_RANGE = 1u << 3,
  DXL_ERR_CHECKSUM = 1u << 4,
  DXL_ERR_OVERLOAD = 1u << 5,
  DXL_ERR_INSTRUCTION = 1u << 6,
};

/* AX-12A control table addresses, named as in the ROBOTIS e-manual (ax-12a). */
enum ax12_address {
  AX_MODEL_NUMBER = 0,          /* 2 bytes, EEPROM */
  AX_FIRMWARE_VERSION = 2,
  AX_ID = 3,
  AX_BAUD_RATE = 4,
  AX_RETURN_DELAY_TIME = 5,
  AX_CW_ANGLE_LIMIT = 6,        /* 2 bytes */
  AX_CCW_ANGLE_LIMIT = 8,       /* 2 bytes */
  AX_TEMPERATURE_LIMIT = 11,
  AX_MIN_VOLTAGE_LIMIT = 12,
  AX_MAX_VOLTAGE_LIMIT = 13,
  AX_MAX_TORQUE = 14,           /* 2 bytes */
  AX_STATUS_RETURN_LEVEL = 16,
  AX_ALARM_LED = 17,
  AX_ALARM_SHUTDOWN = 18,
  AX_EEPROM_END = 19,
  AX_TORQUE_ENABLE = 24,        /* RAM from here */
  AX_LED = 25,
  AX_CW_COMPLIANCE_MARGIN = 26,
  AX_CCW_COMPLIANCE_MARGIN = 27,
  AX_CW_COMPLIANCE_SLOPE = 28,
  AX_CCW_COMPLIANCE_SLOPE = 29,
  AX_GOAL_POSITION = 30,        /* 2 bytes */
  AX_MOVING_SPEED = 32,         /* 2 bytes */
  AX_TORQUE_LIMIT = 34,         /* 2 bytes */
  AX_PRESENT_POSITION = 36,     /* 2 bytes */
  AX_PRESENT_SPEED = 38,        /* 2 bytes */
  AX_PRESENT_LOAD = 40,         /* 2 bytes */
  AX_PRESENT_VOLTAGE = 42,
  AX_PRESENT_TEMPERATURE = 43,
  AX_REGISTERED = 44,
  AX_MOVING = 46,
  AX_LOCK = 47,
  AX_PUNCH = 48,                /* 2 bytes */
  AX_CONTROL_TABLE_BYTES = 50,
};

#define AX12A_MODEL_NUMBER 12u
#define AX12A_POSITION_MAX 1023u
#define AX12A_POSITION_CENTER 512u
#define AX12A_RANGE_DEG 300.0 /* Goal Position 0..1023 spans 0..300 degrees */

/* Checksum over ID .. last parameter (count bytes from bytes[0]). */
uint8_t dxl_checksum(const uint8_t *bytes, size_t count);

/* Writes a complete packet (instruction or status: inst_or_error is the fifth byte) into out.
 * Returns its length, or 0 if it does not fit in out_cap or has too many parameters. */
size_t dxl_encode(uint8_t *out, size_t out_cap, uint8_t id, uint8_t inst_or_error, const uint8_t *params,
                  size_t param_count);

/* SYNC_WRITE of data_len bytes at start_addr to count servos: ids[i] gets data[i*data_len ...]. */
size_t dxl_encode_sync_write(uint8_t *out, size_t out_cap, uint8_t start_addr, uint8_t data_len,
                             const uint8_t *ids, const uint8_t *data, size_t count);

/* One packet as parsed: params points into the parser's buffer and is valid until the next feed. */
typedef struct {
  uint8_t id;
  uint8_t inst_or_error;
  uint8_t param_count;
  const uint8_t *params;
} dxl_packet_t;

typedef enum {
  DXL_PARSE_PENDING = 0, /* need more bytes */
  DXL_PARSE_PACKET,      /* *packet holds a packet with a valid checksum */
  DXL_PARSE_BAD_CHECKSUM,/* a whole packet arrived with a wrong checksum; *packet has its id */
  DXL_PARSE_BAD_LENGTH,  /* LEN below 2, or above the parser's bound: the frame was dropped; *packet has its id */
} dxl_parse_result_t;

/* Byte-at-a-time parser, for instruction and status packets alike (same framing). A caller that
 * sees a gap of more than 100 ms between bytes calls dxl_parser_reset, as a servo does. */
typedef struct {
  uint8_t state;
  uint8_t id;
  uint8_t length;
  uint8_t max_length; /* a LEN above it is refused (dxl_parser_expect); 0xFF after dxl_parser_reset */
  uint8_t inst_or_error;
  uint8_t received;
  uint8_t sum;
  uint8_t params[DXL_PARAMS_MAX];
} dxl_parser_t;

void dxl_parser_reset(dxl_parser_t *parser);
/* Resets the parser and, until the next dxl_parser_reset, refuses a frame whose LEN byte is above
 * max_length (DXL_PARSE_BAD_LENGTH at that byte, then a search for the next header). A reader that knows
 * the one reply it waits for bounds it so, and a corrupted LEN cannot make the parser take the packets
 * behind it as parameters. */
void dxl_parser_expect(dxl_parser_t *parser, uint8_t max_length);
dxl_parse_result_t dxl_parser_feed(dxl_parser_t *parser, uint8_t byte, dxl_packet_t *packet);
/* Feeds bytes[0..length) as dxl_parser_feed would one at a time, up to and including the first byte
 * that gives a result other than DXL_PARSE_PENDING. Returns the number of bytes used and sets *result to
 * that byte's result (DXL_PARSE_PENDING if all were used without one). Cheaper per byte: no call per
 * byte, and a packet's parameters are taken in one run. */
size_t dxl_parser_feed_bytes(dxl_parser_t *parser, const uint8_t *bytes, size_t length, dxl_packet_t *packet,
                             dxl_parse_result_t *result);

static inline uint8_t dxl_lo(uint16_t v) { return (uint8_t)(v & 0xFFu); }
static inline uint8_t dxl_hi(uint16_t v) { return (uint8_t)(v >> 8); }
static inline uint16_t dxl_word(uint8_t lo, uint8_t hi) { return (uint16_t)(lo | (hi << 8)); }

#ifdef __cplusplus
}
#endif
#endif
