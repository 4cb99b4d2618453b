#include "gpio.h"

void gpio_configure(gpio_t *port, uint32_t pin, uint32_t cnf_mode) {
  volatile uint32_t *cr = pin < GPIO_PINS_PER_CR ? &port->CRL : &port->CRH;
  uint32_t shift = (pin % GPIO_PINS_PER_CR) * GPIO_CR_FIELD_BITS;
  *cr = (*cr & ~(GPIO_CR_FIELD_MASK << shift)) | (cnf_mode << shift);
}
