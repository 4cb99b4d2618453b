/* Interrupt priorities and enabling an interrupt in the NVIC (PM0056 §4.3). A leaf of the board: it
 * uses registers only. */
#ifndef GAIT_STM32F103_NVIC_H
#define GAIT_STM32F103_NVIC_H

#include <stdint.h>

#include "stm32f103_regs.h"

/* Interrupt priorities, most urgent first: the Dynamixel direction switch must follow TC within a few
 * microseconds (a servo answers after its return delay), then the tick, then the slow peripherals. */
enum irq_level {
  IRQ_LEVEL_DXL = 0,
  IRQ_LEVEL_TICK = 1,
  IRQ_LEVEL_ADC = 2,
  IRQ_LEVEL_PC = 3,
};

/* Sets an interrupt's priority (NVIC_IPR) to a level (0 = most urgent) and enables it (NVIC_ISER). */
void nvic_enable(enum stm32f103_irq irq, uint32_t level);

#endif
