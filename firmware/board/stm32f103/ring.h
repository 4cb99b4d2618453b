/* Byte ring between one interrupt handler and the main loop: one side only pushes, the other only
 * pops. Indices run freely and wrap at 2^32; the capacity is a power of two, so index & mask is the
 * slot and head - tail the fill. Each side writes only its own index, with a single aligned store, so
 * no lock is needed on a single core; a compiler barrier orders the data before the index. */
#ifndef GAIT_STM32F103_RING_H
#define GAIT_STM32F103_RING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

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

/* Pops up to capacity bytes into out and returns the count. Each index is accessed once for the whole
 * run rather than once per byte, which keeps draining a status reply cheap on the control tick. */
static inline size_t ring_pop_many(ring_t *ring, uint8_t *out, size_t capacity) {
  const uint32_t tail = ring->tail;
  const uint32_t fill = ring->head - tail;
  const uint32_t n = fill < capacity ? fill : (uint32_t)capacity;
  cpu_compiler_barrier(); /* the data is read only after the head that covers it */
  /* At most two runs: up to the end of the storage, then the wrapped rest (usually nothing). */
  const uint32_t from = tail & ring->mask;
  const uint32_t to_end = ring->mask + 1u - from;
  const uint32_t first = n < to_end ? n : to_end;
  memcpy(out, &ring->data[from], first);
  memcpy(out + first, ring->data, n - first);
  cpu_compiler_barrier();
  ring->tail = tail + n;
  return n;
}

static inline bool ring_empty(const ring_t *ring) { return ring->head == ring->tail; }

#endif
