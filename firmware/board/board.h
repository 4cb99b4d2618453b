/* The board boundary: the only header through which firmware/core reaches the hardware.
 *
 * Two boards implement it: firmware/board/stm32f103/ (the CM-530's registers, interrupts and flash) and
 * firmware/board/posix/ (a host process for tests and the virtual robot). The core calls down through
 * these functions from its main loop (thread mode), never from an interrupt; a board does its own
 * interrupt work and hands the results over here. Nothing above this header includes a register. */
#ifndef GAIT_FIRMWARE_BOARD_H
#define GAIT_FIRMWARE_BOARD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Start-up and status ------------------------------------------------------------------------ */

/* What the board found while starting or running; the core copies these bits into its fault log. */
enum board_status_bit {
  BOARD_STATUS_HSE_FAILED = 1u << 0,     /* the crystal did not start: running from the internal RC */
  BOARD_STATUS_PLL_FAILED = 1u << 1,     /* the PLL did not lock: running at 8 MHz */
  BOARD_STATUS_HSE_LOST = 1u << 2,       /* the crystal stopped while running (clock security system) */
  BOARD_STATUS_BAUD_INEXACT = 1u << 3,   /* a UART is more than 2 % off its rate (e.g. 1 Mbps at 8 MHz) */
  BOARD_STATUS_WATCHDOG_RESET = 1u << 4, /* the last reset came from the independent watchdog */
  BOARD_STATUS_DXL_RX_LOST = 1u << 5,    /* Dynamixel bytes were lost (UART overrun or a full buffer) */
  BOARD_STATUS_PC_RX_LOST = 1u << 6,     /* PC bytes were lost */
  BOARD_STATUS_UART_ERROR = 1u << 7,     /* a framing or noise error on either UART */
};

/* Brings up clocks, pins, UARTs, ADC and watchdog; call once, first. Every other function needs it. */
void board_init(void);
/* BOARD_STATUS_* bits raised since board_init; they stay raised. */
uint32_t board_status(void);

/* ---- Control tick ------------------------------------------------------------------------------- */

#define BOARD_TICK_US_MIN 2000u /* 500 Hz */
#define BOARD_TICK_US_MAX 8000u /* 125 Hz */

/* Starts (or restarts) the periodic control tick; false, and nothing changes, outside MIN..MAX. */
bool board_tick_start(uint32_t period_us);
/* Sleeps until the next tick; returns the ticks passed since the previous call (1 unless the caller
 * overran, then more). 0 means the board ended the run: only the POSIX board does (tick limit, signal). */
uint32_t board_tick_wait(void);
/* Monotonic microseconds since board_init; wraps at 2^32 (71 minutes), so compare by subtraction. */
uint32_t board_micros(void);
/* Free-running count of CPU clock cycles (from SysTick), for timing short stretches of code such as one
 * tick; wraps, so subtract. The POSIX board counts nanoseconds of its clock instead. */
uint32_t board_cycles(void);
/* Free-running count, in board_cycles() units, of the time spent in the board's interrupt handlers
 * (UART bytes, ADC conversions, the tick), so that a caller timing a stretch of code can tell its own
 * work from the handlers that ran in the middle of it; wraps, so subtract. The POSIX board has no
 * interrupts and returns 0. */
uint32_t board_irq_cycles(void);

/* ---- Dynamixel bus (USART1, 1 Mbps, half duplex) ------------------------------------------------ */

/* Starts sending one packet: the bus turns to transmit for it and back to receive once its last stop
 * bit is out. The bytes are not copied and must stay unchanged until board_dxl_tx_busy() is false.
 * Returns false, sending nothing, while a packet is still going out or if length is 0. */
bool board_dxl_send(const uint8_t *packet, size_t length);
/* True from board_dxl_send until the bus is back in receive. */
bool board_dxl_tx_busy(void);
/* Moves up to capacity bytes received from the bus since the last call into out; returns the count. */
size_t board_dxl_receive(uint8_t *out, size_t capacity);

/* ---- PC link (USART3, 57600 8N1) ---------------------------------------------------------------- */

/* Queues bytes for the PC; returns how many were queued (fewer if the queue is full). */
size_t board_pc_send(const uint8_t *bytes, size_t length);
/* Moves up to capacity bytes received from the PC into out; returns the count. */
size_t board_pc_receive(uint8_t *out, size_t capacity);

/* ---- LEDs and buttons --------------------------------------------------------------------------- */

typedef enum {
  BOARD_LED_POWER,
  BOARD_LED_TXD,
  BOARD_LED_RXD,
  BOARD_LED_AUX,
  BOARD_LED_MANAGE,
  BOARD_LED_PROGRAM,
  BOARD_LED_PLAY,
  BOARD_LED_COUNT,
} board_led_t;

/* Button bits, numbered as the stock firmware's "Button" value (R=1, L=2, D=4, U=8, START=16). */
#define BOARD_BUTTON_RIGHT 0x01u
#define BOARD_BUTTON_LEFT 0x02u
#define BOARD_BUTTON_DOWN 0x04u
#define BOARD_BUTTON_UP 0x08u
#define BOARD_BUTTON_START 0x10u

/* Switches one LED on or off (polarity is the board's business). */
void board_led_set(board_led_t led, bool on);
/* BOARD_BUTTON_* bits of the buttons held down now, not debounced: sample once per tick. */
uint8_t board_buttons(void);

/* ---- Buzzer ------------------------------------------------------------------------------------ */

/* Sounds the buzzer at tone_hz, or silences it with 0; it keeps sounding until the next call. The
 * board approximates the tone to its timer resolution (BOARD_BUZZER_TONE_HZ_MIN..MAX). */
#define BOARD_BUZZER_TONE_HZ_MIN 100u
#define BOARD_BUZZER_TONE_HZ_MAX 10000u
void board_buzzer_tone(uint32_t tone_hz);

/* ---- Analog ------------------------------------------------------------------------------------- */

typedef enum {
  BOARD_ADC_GYRO_X,  /* external port 3 (GS-12 X axis) */
  BOARD_ADC_GYRO_Y,  /* external port 4 (GS-12 Y axis) */
  BOARD_ADC_BATTERY, /* VDD_VOLT divider on PC3 */
  BOARD_ADC_COUNT,
} board_adc_t;

#define BOARD_ADC_MAX 4095u /* 12-bit conversions */
#define BOARD_ADC_SAMPLE_TICKS 2u /* every channel is converted at least once per this many ticks */

/* Latest 12-bit sample of a channel, converted in the background (see BOARD_ADC_SAMPLE_TICKS). Returns
 * false if no fresh sample exists (none converted within the last few ticks: no ADC, or it stopped). */
bool board_adc_read(board_adc_t channel, uint16_t *raw12);

/* ---- Watchdog ----------------------------------------------------------------------------------- */

/* Restarts the independent watchdog, which board_init starts; missing it for about 0.5 s resets. */
void board_watchdog_kick(void);

/* ---- Gait table banks in internal flash --------------------------------------------------------- */

/* Two banks, each BOARD_BANK_TABLE_BYTES for a table image followed by one page for the bank header the
 * core writes (core/bank.h). Bank 0 holds the compiled-in table on the CM-530. The core names flash only
 * as (bank, offset): a board refuses any offset outside the bank, so no call can reach the code or the
 * bootloader. Flash is NOR: erasing sets a page to 0xFF bytes, programming a half-word needs it erased. */
#define BOARD_BANK_COUNT 2u
#define BOARD_FLASH_PAGE_BYTES 2048u /* the STM32F103RE's (high-density) page, RM0008 §3.3.3 */
#define BOARD_BANK_TABLE_BYTES 16384u /* GT_TABLE_BYTES_MAX */
#define BOARD_BANK_BYTES (BOARD_BANK_TABLE_BYTES + BOARD_FLASH_PAGE_BYTES)
#define BOARD_FLASH_ERASED_HALFWORD 0xFFFFu

typedef enum {
  BOARD_FLASH_OK = 0,
  BOARD_FLASH_ERR_ADDRESS = 1,  /* bank, offset or alignment outside the banks: nothing was touched */
  BOARD_FLASH_ERR_TIMEOUT = 2,  /* FLASH_SR.BSY did not clear in time */
  BOARD_FLASH_ERR_PROGRAM = 3,  /* FLASH_SR.PGERR: the half-word was not erased */
  BOARD_FLASH_ERR_PROTECT = 4,  /* FLASH_SR.WRPRTERR: the page is write protected */
  BOARD_FLASH_ERR_VERIFY = 5,   /* the operation reported success but the read-back differs */
  BOARD_FLASH_ERR_LOCKED = 6,   /* the unlock sequence did not unlock FLASH_CR */
} board_flash_result_t;

/* Bank contents, memory-mapped (BOARD_BANK_BYTES), or NULL for a bank number that does not exist. */
const uint8_t *board_flash_bank(uint8_t bank);
/* Erases the page holding offset (a multiple of BOARD_FLASH_PAGE_BYTES). Blocks for the erase, up to
 * tens of milliseconds on the CM-530 (the CPU stalls on flash reads meanwhile): never call it while
 * walking. */
board_flash_result_t board_flash_erase_page(uint8_t bank, uint32_t offset);
/* Programs one half-word at an even offset, which must read BOARD_FLASH_ERASED_HALFWORD. */
board_flash_result_t board_flash_program(uint8_t bank, uint32_t offset, uint16_t value);

#ifdef __cplusplus
}
#endif
#endif
