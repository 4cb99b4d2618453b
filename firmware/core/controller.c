#include "controller.h"

#include <string.h>

#include "app.h"
#include "board.h"
#include "gait/static_assert.h"

GAIT_STATIC_ASSERT(CT_BYTES <= DXL_PARAMS_MAX, "a READ of the whole table fits one status packet");
GAIT_STATIC_ASSERT(CT_CONTROLLER_ID <= DXL_ID_MAX, "the controller ID is a valid Dynamixel ID");
GAIT_STATIC_ASSERT(CT_UPLOAD_DATA + CT_UPLOAD_DATA_BYTES == CT_BYTES, "the upload window ends the table");
GAIT_STATIC_ASSERT(CT_UPLOAD_DATA_BYTES % 2u == 0u, "a full window is whole half-words");
GAIT_STATIC_ASSERT(CT_BALANCE_HIP_ROLL + 2 * BALANCE_GROUPS == CT_TICK_CYCLES_WALK_MAX, "four i16 gains, in group order");

#define READ_PARAMS 2u      /* start address, length */
#define WRITE_PARAMS_MIN 2u /* start address, at least one byte */
GAIT_STATIC_ASSERT(CONTROLLER_RX_CHUNK_BYTES <= UINT8_MAX, "rx_length and rx_next index the chunk");
#define NO_ERROR 0u
#define GAIN_BYTES 2u /* each balance gain is an i16 */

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
  table[CT_ACTIVE_BANK] = app->bank.active;
  table[CT_UPLOAD_STATUS] = (uint8_t)app->bank.upload;
  put_u32(table, CT_BANK_SEQUENCE, app->bank.sequence);
  put_u16(table, CT_UPLOAD_BYTES, app->bank.staged_bytes);
  table[CT_UPLOAD_TABLE_STATUS] = (uint8_t)app->bank.staged_table_status;
  table[CT_UPLOAD_FLASH_ERROR] = (uint8_t)app->bank.flash_error;
  put_u16(table, CT_FAULT_CAUSES, app->fault_log.causes);
  put_u32(table, CT_FAULT_TICK, app->fault_log.tick);
  table[CT_FAULT_STATE] = app->fault_log.state;
  table[CT_FAULT_SERVO_ID] = app->fault_log.servo_id;
  table[CT_FAULT_SERVO_ERROR] = app->fault_log.servo_error;
  table[CT_SERVO_VOLTAGE] = app->monitor.voltage_dv;
  put_u16(table, CT_GYRO_ROLL_TILT, (uint16_t)monitor_tilt_ddeg(&app->monitor, MONITOR_AXIS_ROLL));
  put_u16(table, CT_GYRO_PITCH_TILT, (uint16_t)monitor_tilt_ddeg(&app->monitor, MONITOR_AXIS_PITCH));
  put_u32(table, CT_SERVO_REPLIES, app->monitor.replies);
  put_u16(table, CT_FALLBACKS, app->stats.fallbacks);
  put_u32(table, CT_TICK_CYCLES_WALK_MAX, app->stats.tick_cycles_walk_max);
  put_u32(table, CT_TICK_WORK_CYCLES_WALK_MAX, app->stats.tick_work_cycles_walk_max);
  put_u32(table, CT_TICK_IRQ_CYCLES_WALK_MAX, app->stats.tick_irq_cycles_walk_max);
  for (unsigned g = 0; g < BALANCE_GROUPS; ++g)
    put_u16(table, CT_BALANCE_HIP_ROLL + GAIN_BYTES * g, (uint16_t)app->balance.gain[g]);
}

/* A WRITE of whole gains inside the balance block: every value checked before any is applied. */
static uint8_t write_gains(app_t *app, uint8_t address, const uint8_t *data, uint8_t length) {
  const unsigned offset = (unsigned)(address - CT_BALANCE_HIP_ROLL);
  const unsigned first = offset / GAIN_BYTES, count = length / GAIN_BYTES;
  if (offset % GAIN_BYTES != 0u || length % GAIN_BYTES != 0u || first + count > BALANCE_GROUPS) return DXL_ERR_RANGE;
  int16_t gains[BALANCE_GROUPS];
  for (unsigned i = 0; i < count; ++i) {
    gains[i] = (int16_t)dxl_word(data[GAIN_BYTES * i], data[GAIN_BYTES * i + 1u]);
    if (gains[i] > BALANCE_GAIN_MAX || gains[i] < -BALANCE_GAIN_MAX) return DXL_ERR_RANGE;
  }
  for (unsigned i = 0; i < count; ++i) app->balance.gain[first + i] = gains[i];
  return NO_ERROR;
}

/* An upload step that did not do what it was asked is a Range error; CT_UPLOAD_STATUS says why. */
static uint8_t upload_error(bank_upload_status_t status, bank_upload_status_t wanted) {
  return status == wanted ? NO_ERROR : DXL_ERR_RANGE;
}

/* Applies a WRITE; all of it or, if any byte is not writable or a value is unknown, none of it. Three
 * things are writable: COMMAND, one byte; the balance gains, whole 16-bit values; and the upload window,
 * which takes a chunk of the table being staged (up to CT_UPLOAD_DATA_BYTES, from its first address). */
static uint8_t write_table(app_t *app, uint8_t address, const uint8_t *data, uint8_t length) {
  if (address == CT_UPLOAD_DATA && length <= CT_UPLOAD_DATA_BYTES)
    return upload_error(app_upload_chunk(app, data, length), BANK_UPLOAD_STAGING);
  if (address >= CT_BALANCE_HIP_ROLL && address < CT_TICK_CYCLES_WALK_MAX) return write_gains(app, address, data, length);
  if (address != CT_COMMAND || length != 1u) return DXL_ERR_RANGE;
  switch (data[0]) {
    case CT_COMMAND_NONE: return NO_ERROR;
    case CT_COMMAND_WALK: app_request_walk(app); return NO_ERROR;
    case CT_COMMAND_STOP: app_request_stop(app); return NO_ERROR;
    case CT_COMMAND_UPLOAD_BEGIN: return upload_error(app_upload_begin(app), BANK_UPLOAD_STAGING);
    case CT_COMMAND_UPLOAD_COMMIT: return upload_error(app_upload_commit(app), BANK_UPLOAD_COMMITTED);
    case CT_COMMAND_CLEAR_FAULTS: return app_request_clear(app) ? NO_ERROR : DXL_ERR_RANGE;
    case CT_COMMAND_FALLBACK: app_request_fallback(app); return NO_ERROR;
    default: return DXL_ERR_RANGE;
  }
}

static void reply(controller_t *c, uint8_t error, const uint8_t *params, uint8_t count) {
  size_t length = dxl_encode(c->reply, sizeof c->reply, CT_CONTROLLER_ID, error, params, count);
  /* The PC queue holds several replies; it only overflows if the PC sends requests without reading the
   * answers. Then the tail of this reply is lost (the PC sees a bad packet) and it is counted here. */
  if (length == 0 || board_pc_send(c->reply, length) != length) c->replies_dropped++;
}

/* Answers one request; true if it was an accepted WRITE of CT_COMMAND, which the tick has yet to act on. */
static bool handle(controller_t *c, app_t *app, const dxl_packet_t *packet) {
  const bool broadcast = packet->id == DXL_BROADCAST_ID;
  if (!broadcast && packet->id != CT_CONTROLLER_ID) return false; /* for someone else */
  c->packets++;
  uint8_t error = NO_ERROR;
  const uint8_t *data = NULL;
  uint8_t count = 0;
  bool command = false;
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
      command = packet->params[0] == CT_COMMAND && error == NO_ERROR;
      break;
    default:
      error = DXL_ERR_INSTRUCTION;
      break;
  }
  if (!broadcast) reply(c, error, data, count);
  return command;
}

void controller_poll(controller_t *c, app_t *app) {
  for (;;) {
    if (c->rx_next == c->rx_length) {
      const size_t n = board_pc_receive(c->rx, sizeof c->rx);
      if (n == 0) return;
      const uint32_t now = board_micros();
      if (now - c->last_byte_us > CONTROLLER_BYTE_GAP_US) dxl_parser_reset(&c->parser);
      c->last_byte_us = now;
      c->rx_length = (uint8_t)n;
      c->rx_next = 0;
    }
    while (c->rx_next < c->rx_length) {
      dxl_packet_t packet;
      dxl_parse_result_t result = dxl_parser_feed(&c->parser, c->rx[c->rx_next++], &packet);
      if (result == DXL_PARSE_PACKET) {
        if (handle(c, app, &packet)) return; /* the rest after the tick has acted on the command */
      } else if (result != DXL_PARSE_PENDING) {
        c->bad_packets++;
        /* A servo tells its sender about a corrupted packet addressed to it; so does the controller. */
        if (result == DXL_PARSE_BAD_CHECKSUM && packet.id == CT_CONTROLLER_ID) reply(c, DXL_ERR_CHECKSUM, NULL, 0);
      }
    }
  }
}
