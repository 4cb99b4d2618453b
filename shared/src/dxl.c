#include "gait/dxl.h"

#include "gait/static_assert.h"

GAIT_STATIC_ASSERT(DXL_PACKET_BYTES_MAX == 259u, "FF FF ID LEN + up to 255 LEN-counted bytes");
GAIT_STATIC_ASSERT(AX_GOAL_POSITION + 2 == AX_MOVING_SPEED, "goal position is 2 bytes");

/* LEN counts INST|ERR and CHK besides the parameters. */
#define DXL_LEN_OVERHEAD 2u

enum parser_state { WAIT_HEADER1, WAIT_HEADER2, WAIT_ID, WAIT_LENGTH, WAIT_INSTRUCTION, WAIT_PARAMS, WAIT_CHECKSUM };

uint8_t dxl_checksum(const uint8_t *bytes, size_t count) {
  uint8_t sum = 0;
  for (size_t i = 0; i < count; ++i) sum = (uint8_t)(sum + bytes[i]);
  return (uint8_t)~sum;
}

size_t dxl_encode(uint8_t *out, size_t out_cap, uint8_t id, uint8_t inst_or_error, const uint8_t *params,
                  size_t param_count) {
  size_t total = DXL_OVERHEAD_BYTES + param_count;
  if (param_count > DXL_PARAMS_MAX || total > out_cap) return 0;
  out[0] = DXL_HEADER_BYTE;
  out[1] = DXL_HEADER_BYTE;
  out[2] = id;
  out[3] = (uint8_t)(param_count + DXL_LEN_OVERHEAD);
  out[4] = inst_or_error;
  for (size_t i = 0; i < param_count; ++i) out[DXL_PREFIX_BYTES + i] = params[i];
  out[total - 1u] = dxl_checksum(out + 2, total - 3u);
  return total;
}

size_t dxl_encode_sync_write(uint8_t *out, size_t out_cap, uint8_t start_addr, uint8_t data_len,
                             const uint8_t *ids, const uint8_t *data, size_t count) {
  /* Parameters: start address, data length, then {id, data...} per servo. */
  size_t param_count = 2u + count * (1u + (size_t)data_len);
  size_t total = DXL_OVERHEAD_BYTES + param_count;
  if (param_count > DXL_PARAMS_MAX || total > out_cap) return 0;
  out[0] = DXL_HEADER_BYTE;
  out[1] = DXL_HEADER_BYTE;
  out[2] = DXL_BROADCAST_ID;
  out[3] = (uint8_t)(param_count + DXL_LEN_OVERHEAD);
  out[4] = DXL_INST_SYNC_WRITE;
  uint8_t *p = out + DXL_PREFIX_BYTES;
  *p++ = start_addr;
  *p++ = data_len;
  for (size_t i = 0; i < count; ++i) {
    *p++ = ids[i];
    for (uint8_t b = 0; b < data_len; ++b) *p++ = data[i * data_len + b];
  }
  out[total - 1u] = dxl_checksum(out + 2, total - 3u);
  return total;
}

/* Back to the header search; the LEN bound stays. */
static void restart(dxl_parser_t *parser) {
  parser->state = WAIT_HEADER1;
  parser->received = 0;
}

void dxl_parser_expect(dxl_parser_t *parser, uint8_t max_length) {
  restart(parser);
  parser->max_length = max_length;
}

void dxl_parser_reset(dxl_parser_t *parser) { dxl_parser_expect(parser, UINT8_MAX); }

/* The state machine for one byte; inline so that dxl_parser_feed_bytes runs it without a call. */
static inline dxl_parse_result_t feed_byte(dxl_parser_t *ps, uint8_t byte, dxl_packet_t *packet) {
  switch (ps->state) {
    case WAIT_HEADER1:
      if (byte == DXL_HEADER_BYTE) ps->state = WAIT_HEADER2;
      return DXL_PARSE_PENDING;
    case WAIT_HEADER2:
      ps->state = byte == DXL_HEADER_BYTE ? WAIT_ID : WAIT_HEADER1;
      return DXL_PARSE_PENDING;
    case WAIT_ID:
      /* A third FF is still header (ID 0xFF is not valid): keep waiting for the ID. */
      if (byte != DXL_HEADER_BYTE) {
        ps->id = byte;
        ps->state = WAIT_LENGTH;
      }
      return DXL_PARSE_PENDING;
    case WAIT_LENGTH:
      if (byte < DXL_LEN_OVERHEAD || byte > ps->max_length) {
        packet->id = ps->id;
        restart(ps);
        return DXL_PARSE_BAD_LENGTH;
      }
      ps->length = byte;
      ps->sum = (uint8_t)(ps->id + byte);
      ps->state = WAIT_INSTRUCTION;
      return DXL_PARSE_PENDING;
    case WAIT_INSTRUCTION:
      ps->inst_or_error = byte;
      ps->sum = (uint8_t)(ps->sum + byte);
      ps->received = 0;
      ps->state = ps->length == DXL_LEN_OVERHEAD ? WAIT_CHECKSUM : WAIT_PARAMS;
      return DXL_PARSE_PENDING;
    case WAIT_PARAMS:
      ps->params[ps->received++] = byte;
      ps->sum = (uint8_t)(ps->sum + byte);
      if (ps->received == ps->length - DXL_LEN_OVERHEAD) ps->state = WAIT_CHECKSUM;
      return DXL_PARSE_PENDING;
    case WAIT_CHECKSUM: {
      packet->id = ps->id;
      packet->inst_or_error = ps->inst_or_error;
      packet->param_count = ps->received;
      packet->params = ps->params;
      uint8_t expected = (uint8_t)~ps->sum;
      bool ok = expected == byte;
      restart(ps);
      return ok ? DXL_PARSE_PACKET : DXL_PARSE_BAD_CHECKSUM;
    }
    default:
      restart(ps);
      return DXL_PARSE_PENDING;
  }
}

dxl_parse_result_t dxl_parser_feed(dxl_parser_t *ps, uint8_t byte, dxl_packet_t *packet) {
  return feed_byte(ps, byte, packet);
}

size_t dxl_parser_feed_bytes(dxl_parser_t *ps, const uint8_t *bytes, size_t length, dxl_packet_t *packet,
                             dxl_parse_result_t *result) {
  size_t i = 0;
  while (i < length) {
    if (ps->state == WAIT_PARAMS) {
      /* The parameters in one run: each is stored and summed, and only the last changes the state. */
      const size_t wanted = (size_t)(ps->length - DXL_LEN_OVERHEAD) - ps->received;
      const size_t run = wanted < length - i ? wanted : length - i;
      uint8_t *to = &ps->params[ps->received];
      uint8_t sum = ps->sum;
      for (size_t k = 0; k < run; ++k) {
        to[k] = bytes[i + k];
        sum = (uint8_t)(sum + bytes[i + k]);
      }
      ps->sum = sum;
      ps->received = (uint8_t)(ps->received + run);
      if (run == wanted) ps->state = WAIT_CHECKSUM;
      i += run;
      continue;
    }
    const dxl_parse_result_t r = feed_byte(ps, bytes[i++], packet);
    if (r != DXL_PARSE_PENDING) {
      *result = r;
      return i;
    }
  }
  *result = DXL_PARSE_PENDING;
  return length;
}
