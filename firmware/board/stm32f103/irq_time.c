#include "irq_time.h"

#include "stm32f103_regs.h"

static volatile uint32_t total_cycles;

irq_time_t irq_time_begin(void) {
  irq_time_t begin = {STK->VAL, total_cycles};
  return begin;
}

void irq_time_end(irq_time_t begin) {
  /* Masked, so that no handler preempts between reading the counter and storing the total. */
  uint32_t primask = cpu_irq_save();
  const uint32_t val = STK->VAL;
  /* SysTick counts down and reloads LOAD: a handler is far shorter than a tick, so it wraps once at
   * most. */
  const uint32_t elapsed = begin.systick_val >= val ? begin.systick_val - val : begin.systick_val + STK->LOAD + 1u - val;
  total_cycles = begin.total + elapsed;
  cpu_irq_restore(primask);
}

uint32_t irq_time_total(void) { return total_cycles; }
