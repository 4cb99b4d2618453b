/* The POSIX board: board.h for a host process, plus the controls a test or the gaitfw-posix program
 * needs to stand in for the CM-530's hardware.
 *
 * Ports are hooks: a transmit function that receives each packet or byte run as it is sent, and a
 * receive function polled for incoming bytes. gaitfw-posix installs hooks over file descriptors (a
 * pseudo-terminal); in-process tests install their own. Time is virtual by default: board_tick_wait()
 * advances the clock by one period and returns at once, so a test steps ticks without sleeping; in real
 * time it sleeps on CLOCK_MONOTONIC. Not thread-safe: one firmware instance per process. */
#ifndef GAIT_FIRMWARE_BOARD_POSIX_H
#define GAIT_FIRMWARE_BOARD_POSIX_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "board.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Receives bytes the firmware sends; for the Dynamixel port, one call per packet. */
typedef void (*board_posix_tx_fn)(void *ctx, const uint8_t *bytes, size_t length);
/* Supplies up to capacity bytes for the firmware to receive; returns the count (0 if none waiting). */
typedef size_t (*board_posix_rx_fn)(void *ctx, uint8_t *out, size_t capacity);

/* Puts the board back as a fresh process has it: no hooks, no table, virtual time at 0, no tick limit,
 * no buttons held, every ADC channel absent, every LED off. Tests call it before each case. */
void board_posix_reset(void);

/* Installs the Dynamixel port's hooks (either may be NULL: sent bytes are dropped, nothing arrives). */
void board_posix_set_dxl_hooks(board_posix_tx_fn tx, board_posix_rx_fn rx, void *ctx);
/* Installs the PC port's hooks. */
void board_posix_set_pc_hooks(board_posix_tx_fn tx, board_posix_rx_fn rx, void *ctx);

/* Copies a table image into flash bank 0 without a bank header, as the CM-530 image holds its
 * compiled-in table; bytes 0 leaves bank 0 erased. Bank 1 is left as it is. Returns false, leaving
 * bank 0 erased, if the image is larger than BOARD_BANK_TABLE_BYTES. */
bool board_posix_set_table(const uint8_t *image, size_t bytes);

/* Power loss during flash writes: after `halfwords` more half-words are programmed, every erase and
 * program fails (BOARD_FLASH_ERR_TIMEOUT) and changes nothing, until board_posix_flash_power_restore.
 * What was programmed stays, so a test "reboots" with board_init + app_init and sees the banks as a
 * CM-530 would after its supply came back. */
void board_posix_flash_power_loss_after(uint32_t halfwords);
void board_posix_flash_power_restore(void);
bool board_posix_flash_power_lost(void);
/* Flash statistics since board_posix_reset, and the banks themselves, for tests to inspect or corrupt. */
uint32_t board_posix_flash_programmed(void);
uint32_t board_posix_flash_erases(void);
uint32_t board_posix_flash_refused(void); /* calls refused for an address outside the banks */
uint8_t *board_posix_flash_bank(uint8_t bank);

/* board_tick_wait() returns 0 after this many ticks (0: no limit). */
void board_posix_set_tick_limit(uint32_t ticks);
/* Real time (sleep until each tick on CLOCK_MONOTONIC) or virtual time (the default). */
void board_posix_set_realtime(bool realtime);
/* Makes the next board_tick_wait() return 0; safe to call from a signal handler. */
void board_posix_stop(void);

/* Buttons held (BOARD_BUTTON_* bits) from now on. */
void board_posix_set_buttons(uint8_t held);
/* An ADC channel's sample from now on; present false makes board_adc_read fail, as with no sensor. */
void board_posix_set_adc(board_adc_t channel, uint16_t raw12, bool present);
/* Raises BOARD_STATUS_* bits, as the hardware board would on a clock or UART fault. */
void board_posix_raise_status(uint32_t bits);

/* What the firmware did, for tests. */
bool board_posix_led(board_led_t led);
uint32_t board_posix_buzzer_hz(void); /* the tone the buzzer sounds now, 0 when silent */
uint32_t board_posix_tick_period_us(void); /* 0 until board_tick_start */
uint32_t board_posix_watchdog_kicks(void);

#ifdef __cplusplus
}
#endif
#endif
