/* board.h on a POSIX host; see board_posix.h. */
#define _POSIX_C_SOURCE 200809L

#include "board_posix.h"

#include <errno.h>
#include <signal.h>
#include <string.h>
#include <time.h>

#include "gait/table.h"

#define MICROS_PER_SECOND 1000000u
#define NANOS_PER_MICRO 1000u
#define NANOS_PER_SECOND 1000000000L

typedef struct {
  board_posix_tx_fn tx;
  board_posix_rx_fn rx;
  void *ctx;
} port_t;

typedef struct {
  port_t dxl;
  port_t pc;
  uint8_t flash[BOARD_BANK_COUNT][BOARD_BANK_BYTES]; /* stands in for the two flash banks */
  uint32_t flash_budget;     /* half-words that may still be programmed before power is lost */
  bool flash_budget_set;
  uint32_t flash_programmed; /* half-words programmed since board_posix_reset */
  uint32_t flash_erases;
  uint32_t flash_refused;    /* calls refused for an address outside the banks */
  uint32_t tick_period_us;
  uint32_t tick_limit;
  uint32_t ticks;
  bool realtime;
  uint32_t virtual_us;
  struct timespec start;    /* CLOCK_MONOTONIC at board_init, real-time mode */
  uint64_t next_deadline_us; /* since start, real-time mode */
  uint8_t buttons;
  uint16_t adc[BOARD_ADC_COUNT];
  bool adc_present[BOARD_ADC_COUNT];
  bool leds[BOARD_LED_COUNT];
  uint32_t buzzer_hz;
  uint32_t status;
  uint32_t kicks;
} posix_board_t;

static posix_board_t board;
static volatile sig_atomic_t stop_requested;

void board_posix_reset(void) {
  memset(&board, 0, sizeof board);
  memset(board.flash, 0xFF, sizeof board.flash); /* erased, as a new chip */
  stop_requested = 0;
}

void board_posix_set_dxl_hooks(board_posix_tx_fn tx, board_posix_rx_fn rx, void *ctx) {
  board.dxl = (port_t){tx, rx, ctx};
}

void board_posix_set_pc_hooks(board_posix_tx_fn tx, board_posix_rx_fn rx, void *ctx) {
  board.pc = (port_t){tx, rx, ctx};
}

bool board_posix_set_table(const uint8_t *image, size_t bytes) {
  /* The compiled-in table: bank 0 without a header, as the CM-530 image has it. */
  memset(board.flash[0], 0xFF, sizeof board.flash[0]);
  if (bytes > BOARD_BANK_TABLE_BYTES) return false;
  if (bytes > 0) memcpy(board.flash[0], image, bytes);
  return true;
}

void board_posix_flash_power_loss_after(uint32_t halfwords) {
  board.flash_budget = halfwords;
  board.flash_budget_set = true;
}

void board_posix_flash_power_restore(void) { board.flash_budget_set = false; }
bool board_posix_flash_power_lost(void) { return board.flash_budget_set && board.flash_budget == 0; }
uint32_t board_posix_flash_programmed(void) { return board.flash_programmed; }
uint32_t board_posix_flash_erases(void) { return board.flash_erases; }
uint32_t board_posix_flash_refused(void) { return board.flash_refused; }
uint8_t *board_posix_flash_bank(uint8_t bank) { return bank < BOARD_BANK_COUNT ? board.flash[bank] : NULL; }

void board_posix_set_tick_limit(uint32_t ticks) { board.tick_limit = ticks; }
void board_posix_set_realtime(bool realtime) { board.realtime = realtime; }
void board_posix_stop(void) { stop_requested = 1; }
void board_posix_set_buttons(uint8_t held) { board.buttons = held; }
void board_posix_raise_status(uint32_t bits) { board.status |= bits; }

void board_posix_set_adc(board_adc_t channel, uint16_t raw12, bool present) {
  if ((unsigned)channel >= BOARD_ADC_COUNT) return;
  board.adc[channel] = raw12 > BOARD_ADC_MAX ? (uint16_t)BOARD_ADC_MAX : raw12;
  board.adc_present[channel] = present;
}

bool board_posix_led(board_led_t led) { return (unsigned)led < BOARD_LED_COUNT && board.leds[led]; }
uint32_t board_posix_tick_period_us(void) { return board.tick_period_us; }
uint32_t board_posix_watchdog_kicks(void) { return board.kicks; }

/* ---- board.h ------------------------------------------------------------------------------------- */

static uint64_t monotonic_us_since_start(void) {
  struct timespec now;
  clock_gettime(CLOCK_MONOTONIC, &now);
  int64_t ns = (int64_t)(now.tv_sec - board.start.tv_sec) * NANOS_PER_SECOND + (now.tv_nsec - board.start.tv_nsec);
  return ns > 0 ? (uint64_t)ns / NANOS_PER_MICRO : 0u;
}

void board_init(void) {
  /* Hooks, table, limits and inputs are set before board_init by the caller; only time restarts. */
  clock_gettime(CLOCK_MONOTONIC, &board.start);
  board.virtual_us = 0;
  board.ticks = 0;
  board.tick_period_us = 0;
}

uint32_t board_status(void) { return board.status; }

bool board_tick_start(uint32_t period_us) {
  if (period_us < BOARD_TICK_US_MIN || period_us > BOARD_TICK_US_MAX) return false;
  board.tick_period_us = period_us;
  board.next_deadline_us = (board.realtime ? monotonic_us_since_start() : board.virtual_us) + period_us;
  return true;
}

uint32_t board_tick_wait(void) {
  if (board.tick_period_us == 0 || stop_requested) return 0;
  if (board.tick_limit != 0 && board.ticks >= board.tick_limit) return 0;
  uint32_t elapsed = 1;
  if (board.realtime) {
    uint64_t now_us = monotonic_us_since_start();
    if (now_us < board.next_deadline_us) {
      struct timespec deadline = board.start;
      uint64_t at_us = board.next_deadline_us;
      deadline.tv_sec += (time_t)(at_us / MICROS_PER_SECOND);
      deadline.tv_nsec += (long)(at_us % MICROS_PER_SECOND) * (long)NANOS_PER_MICRO;
      if (deadline.tv_nsec >= NANOS_PER_SECOND) {
        deadline.tv_sec += 1;
        deadline.tv_nsec -= NANOS_PER_SECOND;
      }
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, NULL) == EINTR) {
        if (stop_requested) return 0;
      }
      now_us = board.next_deadline_us;
    }
    /* Late by whole periods: report them as missed ticks, as the SysTick board would. */
    elapsed = (uint32_t)((now_us - board.next_deadline_us) / board.tick_period_us) + 1u;
    board.next_deadline_us += (uint64_t)elapsed * board.tick_period_us;
  } else {
    board.virtual_us += board.tick_period_us;
  }
  board.ticks += elapsed;
  return elapsed;
}

uint32_t board_micros(void) {
  return board.realtime ? (uint32_t)monotonic_us_since_start() : board.virtual_us;
}

uint32_t board_cycles(void) {
  struct timespec now;
  clock_gettime(CLOCK_MONOTONIC, &now);
  return (uint32_t)((uint64_t)now.tv_sec * (uint64_t)NANOS_PER_SECOND + (uint64_t)now.tv_nsec);
}

uint32_t board_irq_cycles(void) { return 0; }

bool board_dxl_send(const uint8_t *packet, size_t length) {
  if (length == 0) return false;
  /* The host port writes synchronously, so the bus is never busy when the next tick comes. */
  if (board.dxl.tx != NULL) board.dxl.tx(board.dxl.ctx, packet, length);
  return true;
}

bool board_dxl_tx_busy(void) { return false; }

static size_t port_receive(const port_t *port, uint8_t *out, size_t capacity) {
  if (port->rx == NULL || capacity == 0) return 0;
  size_t n = port->rx(port->ctx, out, capacity);
  return n > capacity ? capacity : n;
}

size_t board_dxl_receive(uint8_t *out, size_t capacity) { return port_receive(&board.dxl, out, capacity); }

size_t board_pc_send(const uint8_t *bytes, size_t length) {
  if (board.pc.tx != NULL && length > 0) board.pc.tx(board.pc.ctx, bytes, length);
  return length;
}

size_t board_pc_receive(uint8_t *out, size_t capacity) { return port_receive(&board.pc, out, capacity); }

void board_led_set(board_led_t led, bool on) {
  if ((unsigned)led < BOARD_LED_COUNT) board.leds[led] = on;
}

void board_buzzer_tone(uint32_t tone_hz) { board.buzzer_hz = tone_hz; }

uint32_t board_posix_buzzer_hz(void) { return board.buzzer_hz; }

uint8_t board_buttons(void) { return board.buttons; }

bool board_adc_read(board_adc_t channel, uint16_t *raw12) {
  if ((unsigned)channel >= BOARD_ADC_COUNT || !board.adc_present[channel]) return false;
  *raw12 = board.adc[channel];
  return true;
}

void board_watchdog_kick(void) { board.kicks++; }

const uint8_t *board_flash_bank(uint8_t bank) { return bank < BOARD_BANK_COUNT ? board.flash[bank] : NULL; }

/* The same checks as the CM-530's: a bank that exists, an offset inside it, the alignment. */
static bool flash_address_ok(uint8_t bank, uint32_t offset, uint32_t alignment) {
  bool ok = bank < BOARD_BANK_COUNT && offset < BOARD_BANK_BYTES && offset % alignment == 0u;
  if (!ok) board.flash_refused++;
  return ok;
}

board_flash_result_t board_flash_erase_page(uint8_t bank, uint32_t offset) {
  if (!flash_address_ok(bank, offset, BOARD_FLASH_PAGE_BYTES)) return BOARD_FLASH_ERR_ADDRESS;
  /* A chip without power finishes nothing; the firmware sees a busy flag that never clears. */
  if (board_posix_flash_power_lost()) return BOARD_FLASH_ERR_TIMEOUT;
  memset(&board.flash[bank][offset], 0xFF, BOARD_FLASH_PAGE_BYTES);
  board.flash_erases++;
  return BOARD_FLASH_OK;
}

board_flash_result_t board_flash_program(uint8_t bank, uint32_t offset, uint16_t value) {
  if (!flash_address_ok(bank, offset, sizeof value)) return BOARD_FLASH_ERR_ADDRESS;
  if (board_posix_flash_power_lost()) return BOARD_FLASH_ERR_TIMEOUT;
  uint8_t *at = &board.flash[bank][offset];
  /* As FLASH_SR.PGERR: a half-word that is not erased cannot be programmed (except to zero). */
  if ((at[0] != 0xFFu || at[1] != 0xFFu) && value != 0u) return BOARD_FLASH_ERR_PROGRAM;
  at[0] = (uint8_t)(value & 0xFFu);
  at[1] = (uint8_t)(value >> 8);
  board.flash_programmed++;
  if (board.flash_budget_set) board.flash_budget--;
  return BOARD_FLASH_OK;
}
