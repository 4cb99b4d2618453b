#include "controller.h"

#include <string.h>

#include "app.h"
#include "board.h"
#include "gait/static_assert.h"

GAIT_STATIC_ASSERT(CT_BYTES <= DXL_PARAMS_MAX, "a READ of the whole table fits one status packet");
GAIT_STATIC_ASSERT(CT_CONTROLLER_ID <= DXL_ID_MAX, "the controller ID is a valid Dynamixel ID");
GAIT_STATIC_ASSERT(CT_GYRO_Y_CENTRE + 2 == CT_BYTES, "the last field ends the table");

#define READ_PARAMS 2u      /* start address, length */
#define WRITE_PARAMS_MIN 2u /* start address, at least one byte */
#define PC_RX_CHUNK 32u
#define NO_ERROR 0u

static void put_u16(uint8_t *table, unsigned address, uint32_t value) {
  table[address] = (uint8_t)(value & 0xFFu);
  table[address + 1u] = (uint8_t)((value >> 8) & 0xFFu);
}

static void put_u32(uint8_t *table, unsigned address, uint32_t value) {
  put_u16(table, address, value & 0xFFFFu);
  put_u16(table, address + 2u, value >> 16);
}

static uint32_t adc_or_none(board_adc_t channel) {
  uint16_t raw;
  return board_adc_read(channel, &raw) ? raw : CT_NO_SAMPLE;
}

void controller_init(controller_t *controller) {
  memset(controller, 0, sizeof *controller);
  dxl_parser_reset(&controller->parser);
}

void controller_snapshot(const app_t *app, uint8_t *table) {
  const gt_table_t *t = &app->player.table;
  memset(table, 0, CT_BYTES);
  put_u16(table, CT_MODEL, CT_MODEL_NUMBER);
  table[CT_VERSION] = CT_FIRMWARE_VERSION;
  table[CT_ID] = CT_CONTROLLER_ID;
  table[CT_STATE] = (uint8_t)app->state;
  table[CT_COMMAND] = CT_COMMAND_NONE;
  put_u16(table, CT_FAULTS, app->faults);
  put_u16(table, CT_BOARD_STATUS, app->board_status);
  table[CT_TABLE_STATUS] = (uint8_t)app->table_status;
  table[CT_JOINT_COUNT] = t->joint_count;
  put_u16(table, CT_TICK_US, app->tick_us);
  if (t->image != NULL) memcpy(&table[CT_TABLE_CRC], t->image + GT_OFF_CRC32, sizeof(uint32_t)); /* both LE */
  put_u32(table, CT_TICKS, app->stats.ticks);
  put_u32(table, CT_MISSED_TICKS, app->stats.missed_ticks);
  put_u32(table, CT_FRAMES, app->stats.frames);
  put_u32(table, CT_TICK_CYCLES_LAST, app->stats.tick_cycles_last);
  put_u32(table, CT_TICK_CYCLES_MAX, app->stats.tick_cycles_max);
  put_u16(table, CT_GYRO_X_RAW, adc_or_none(BOARD_ADC_GYRO_X));
  put_u16(table, CT_GYRO_Y_RAW, adc_or_none(BOARD_ADC_GYRO_Y));
  put_u16(table, CT_BATTERY_RAW, adc_or_none(BOARD_ADC_BATTERY));
  put_u32(table, CT_PC_PACKETS, app->controller.packets);
  put_u32(table, CT_PC_BAD, app->controller.bad_packets);
  table[CT_GYRO_STATUS] = (uint8_t)app->gyro.status;
  const bool centred = app->gyro.status == GYRO_OK;
  put_u16(table, CT_GYRO_X_CENTRE, centred ? app->gyro.centre[0] : 0u);
  put_u16(table, CT_GYRO_Y_CENTRE, centred ? app->gyro.centre[1] : 0u);
}

/* Applies a WRITE; all of it or, if any byte is not writable or a value is unknown, none of it. */
static uint8_t write_table(app_t *app, uint8_t address, const uint8_t *data, uint8_t length) {
  for (uint8_t i = 0; i < length; ++i)
    if ((unsigned)address + i != CT_COMMAND) return DXL_ERR_RANGE;
  switch (data[0]) {
    case CT_COMMAND_NONE: return NO_ERROR;
    case CT_COMMAND_WALK: app_request_walk(app); return NO_ERROR;
    case CT_COMMAND_STOP: app_request_stop(app); return NO_ERROR;
    default: return DXL_ERR_RANGE;
  }
}

static void reply(controller_t *c, uint8_t error, const uint8_t *params, uint8_t count) {
  size_t length = dxl_encode(c->reply, sizeof c->reply, CT_CONTROLLER_ID, error, params, count);
  /* The PC queue holds several replies; it only overflows if the PC sends requests without reading the
   * answers. Then the tail of this reply is lost (the PC sees a bad packet) and it is counted here. */
  if (length == 0 || board_pc_send(c->reply, length) != length) c->replies_dropped++;
}

static void handle(controller_t *c, app_t *app, const dxl_packet_t *packet) {
  const bool broadcast = packet->id == DXL_BROADCAST_ID;
  if (!broadcast && packet->id != CT_CONTROLLER_ID) return; /* for someone else */
  c->packets++;
  uint8_t error = NO_ERROR;
  const uint8_t *data = NULL;
  uint8_t count = 0;
  switch (packet->inst_or_error) {
    case DXL_INST_PING:
      break;
    case DXL_INST_READ: {
      if (packet->param_count != READ_PARAMS) {
        error = DXL_ERR_INSTRUCTION;
        break;
      }
      uint8_t address = packet->params[0], length = packet->params[1];
      if (length == 0 || (unsigned)address + length > CT_BYTES) {
        error = DXL_ERR_RANGE;
        break;
      }
      controller_snapshot(app, c->table);
      data = &c->table[address];
      count = length;
      break;
    }
    case DXL_INST_WRITE:
      if (packet->param_count < WRITE_PARAMS_MIN) {
        error = DXL_ERR_INSTRUCTION;
        break;
      }
      error = write_table(app, packet->params[0], &packet->params[1], (uint8_t)(packet->param_count - 1u));
      break;
    default:
      error = DXL_ERR_INSTRUCTION;
      break;
  }
  if (!broadcast) reply(c, error, data, count);
}

void controller_poll(controller_t *c, app_t *app) {
  uint8_t chunk[PC_RX_CHUNK];
  size_t n;
  while ((n = board_pc_receive(chunk, sizeof chunk)) > 0) {
    uint32_t now = board_micros();
    if (now - c->last_byte_us > CONTROLLER_BYTE_GAP_US) dxl_parser_reset(&c->parser);
    c->last_byte_us = now;
    for (size_t i = 0; i < n; ++i) {
      dxl_packet_t packet;
      dxl_parse_result_t result = dxl_parser_feed(&c->parser, chunk[i], &packet);
      if (result == DXL_PARSE_PACKET) {
        handle(c, app, &packet);
      } else if (result != DXL_PARSE_PENDING) {
        c->bad_packets++;
        /* A servo tells its sender about a corrupted packet addressed to it; so does the controller. */
        if (result == DXL_PARSE_BAD_CHECKSUM && packet.id == CT_CONTROLLER_ID) reply(c, DXL_ERR_CHECKSUM, NULL, 0);
      }
    }
  }
}
