/* GPIO pin configuration (RM0008 §9.2.1-9.2.2): the CNF/MODE field of one pin in GPIOx_CRL or _CRH.
 * A leaf of the board: it uses registers only. */
#ifndef GAIT_STM32F103_GPIO_H
#define GAIT_STM32F103_GPIO_H

#include <stdint.h>

#include "stm32f103_regs.h"

/* Sets one pin's CNF/MODE field (GPIO_CNF_* | GPIO_MODE_*), leaving the port's other pins alone. */
void gpio_configure(gpio_t *port, uint32_t pin, uint32_t cnf_mode);

#endif
