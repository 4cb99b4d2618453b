#include "wait.h"

bool wait_flag(const volatile uint32_t *reg, uint32_t mask, uint32_t expected, uint32_t loops) {
  for (uint32_t i = 0; i < loops; ++i)
    if ((*reg & mask) == expected) return true;
  return false;
}
