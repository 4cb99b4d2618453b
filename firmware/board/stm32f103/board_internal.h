/* What the files of the STM32F103 board share with each other; never included above board.h. */
#ifndef GAIT_STM32F103_BOARD_INTERNAL_H
#define GAIT_STM32F103_BOARD_INTERNAL_H

#include <stdbool.h>
#include <stdint.h>

#include "cm530.h"

#define HZ_PER_MHZ 1000000u

/* The clock tree as it came up, measured from RCC_CFGR.SWS rather than assumed. */
typedef struct {
  uint32_t sysclk_hz;
  uint32_t hclk_hz;  /* AHB: core, SysTick */
  uint32_t pclk1_hz; /* APB1: USART3 */
  uint32_t pclk2_hz; /* APB2: USART1, ADC */
  uint32_t status;   /* BOARD_STATUS_HSE_FAILED / _PLL_FAILED */
} clock_tree_t;

/* clock.c: runs the clock tree up to 72 MHz from the crystal, with fallbacks; fills *tree. */
void clock_setup(clock_tree_t *tree);
/* Polls (*reg & mask) == expected up to `loops` times; true if it matched. Every ready-flag wait of
 * the board goes through this, so none can hang. */
bool board_wait_flag(const volatile uint32_t *reg, uint32_t mask, uint32_t expected, uint32_t loops);
/* A poll iteration takes at least this many cycles (load, test, branch, count), so a loop count
 * computed with it waits at least the time asked for. */
#define POLL_CYCLES_MIN 4u
/* Loop count for waiting timeout_us at a CPU clock of at most cpu_hz. */
#define POLL_LOOPS(timeout_us, cpu_hz) ((uint32_t)(timeout_us) * ((cpu_hz) / HZ_PER_MHZ) / POLL_CYCLES_MIN)

/* board.c: ORs BOARD_STATUS_* bits into the status word; callable from any interrupt. */
void board_raise_status(uint32_t bits);
/* board.c: interrupt time for board_irq_cycles. Every handler starts with irq_time_begin and ends with
 * irq_time_end. A handler that preempts another lies inside the outer one's interval, and the outer
 * end replaces the total with its own start value plus its whole interval, so nothing counts twice. */
typedef struct {
  uint32_t systick_val; /* SysTick's down-counter when the handler started */
  uint32_t total;       /* board_irq_cycles() then */
} irq_time_t;
irq_time_t irq_time_begin(void);
void irq_time_end(irq_time_t begin);
/* board.c: SysTick ticks since the tick (re)started, advanced by the SysTick handler. */
uint32_t board_tick_count(void);
/* board.c: the AHB (CPU) clock the board runs at, for timeouts counted in poll loops. */
uint32_t board_hclk_hz(void);
/* board.c: configures one pin's CNF/MODE field. */
void gpio_configure(gpio_t *port, uint32_t pin, uint32_t cnf_mode);
/* board.c: enables an interrupt at a priority level (0 = most urgent). */
void nvic_enable(enum stm32f103_irq irq, uint32_t level);

/* uart.c: USART1 (Dynamixel) and USART3 (PC) with their pins and interrupts. */
void uart_setup(const clock_tree_t *tree);
/* uart.c: runs both transmit state machines from thread mode until they wait on the hardware; call
 * with interrupts masked. */
void uart_poll_transmit(void);
/* adc.c: ADC1 and the analog mux; adc_on_tick (from SysTick) starts one burst of conversions. */
void adc_setup(void);
void adc_on_tick(void);

/* The handlers the board implements; startup.c's vector table holds weak defaults for every other. */
void NMI_Handler(void);
void SysTick_Handler(void);
void USART1_IRQHandler(void);
void USART3_IRQHandler(void);
void ADC1_2_IRQHandler(void);

/* Interrupt priorities, most urgent first: the Dynamixel direction switch must follow TC within a few
 * microseconds (a servo answers after its return delay), then the tick, then the slow peripherals. */
enum irq_level {
  IRQ_LEVEL_DXL = 0,
  IRQ_LEVEL_TICK = 1,
  IRQ_LEVEL_ADC = 2,
  IRQ_LEVEL_PC = 3,
};

#endif
