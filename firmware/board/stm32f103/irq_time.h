/* Time spent in interrupt handlers, measured with SysTick's down-counter (STK_VAL), for
 * board_irq_cycles. A leaf of the board: it uses registers only.
 *
 * Every handler starts with irq_time_begin and ends with irq_time_end. A handler that preempts another
 * lies inside the outer one's interval, and the outer end replaces the total with its own start value
 * plus its whole interval, so nothing counts twice. */
#ifndef GAIT_STM32F103_IRQ_TIME_H
#define GAIT_STM32F103_IRQ_TIME_H

#include <stdint.h>

typedef struct {
  uint32_t systick_val; /* SysTick's down-counter when the handler started */
  uint32_t total;       /* irq_time_total() then */
} irq_time_t;

irq_time_t irq_time_begin(void);
void irq_time_end(irq_time_t begin);
/* SysTick cycles spent in handlers since boot; wraps mod 2^32. */
uint32_t irq_time_total(void);

#endif
