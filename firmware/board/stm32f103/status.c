#include "status.h"

#include "stm32f103_regs.h"

static volatile uint32_t status_bits;

void status_raise(uint32_t bits) {
  uint32_t primask = cpu_irq_save();
  status_bits |= bits;
  cpu_irq_restore(primask);
}

uint32_t status_read(void) { return status_bits; }
