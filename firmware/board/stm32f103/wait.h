/* Bounded waits for a hardware flag. Every ready-flag wait of the board goes through wait_flag, so none
 * can hang. A leaf of the board: it uses registers only. */
#ifndef GAIT_STM32F103_WAIT_H
#define GAIT_STM32F103_WAIT_H

#include <stdbool.h>
#include <stdint.h>

#define HZ_PER_MHZ 1000000u

/* A poll iteration takes at least this many cycles (load, test, branch, count), so a loop count
 * computed with it waits at least the time asked for. */
#define WAIT_CYCLES_MIN 4u
/* Loop count for waiting timeout_us at a CPU clock of at most cpu_hz. */
#define WAIT_LOOPS(timeout_us, cpu_hz) ((uint32_t)(timeout_us) * ((cpu_hz) / HZ_PER_MHZ) / WAIT_CYCLES_MIN)

/* Polls (*reg & mask) == expected up to `loops` times; true if it matched. */
bool wait_flag(const volatile uint32_t *reg, uint32_t mask, uint32_t expected, uint32_t loops);

#endif
