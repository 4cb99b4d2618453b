#include "nvic.h"

void nvic_enable(enum stm32f103_irq irq, uint32_t level) {
  NVIC->IPR[irq] = NVIC_PRIORITY(level);
  NVIC->ISER[(uint32_t)irq / NVIC_IRQS_PER_REG] = 1u << ((uint32_t)irq % NVIC_IRQS_PER_REG);
}
