/* Byte ring between one interrupt handler and the main loop: one side only pushes, the other only
 * pops. Indices run freely and wrap at 2^32; the capacity is a power of two, so index & mask is the
 * slot and head - tail the fill. Each side writes only its own index, with a single aligned store, so
 * no lock is needed on a single core; a compiler barrier orders the data before the index. */
#ifndef GAIT_STM32F103_RING_H
#define GAIT_STM32F103_RING_H

#include <stdbool.h>
#include <stdint.h>

#include "stm32f103_regs.h"

typedef struct {
  volatile uint32_t head; /* written by the producer */
  volatile uint32_t tail; /* written by the consumer */
  uint8_t *data;
  uint32_t mask; /* capacity - 1 */
} ring_t;

#define RING_IS_POWER_OF_TWO(n) ((n) != 0u && ((n) & ((n)-1u)) == 0u)
#define RING_INIT(storage) {0u, 0u, (storage), sizeof(storage) - 1u}

static inline bool ring_push(ring_t *ring, uint8_t byte) {
  uint32_t head = ring->head;
  if (head - ring->tail > ring->mask) return false; /* full */
  ring->data[head & ring->mask] = byte;
  cpu_compiler_barrier();
  ring->head = head + 1u;
  return true;
}

static inline bool ring_pop(ring_t *ring, uint8_t *byte) {
  uint32_t tail = ring->tail;
  if (tail == ring->head) return false; /* empty */
  *byte = ring->data[tail & ring->mask];
  cpu_compiler_barrier();
  ring->tail = tail + 1u;
  return true;
}

static inline bool ring_empty(const ring_t *ring) { return ring->head == ring->tail; }

#endif
