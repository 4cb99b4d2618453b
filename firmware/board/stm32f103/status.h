/* The board's status word (BOARD_STATUS_* bits of board.h), raised by drivers and handlers and read
 * through board_status. A leaf of the board: it uses registers only. */
#ifndef GAIT_STM32F103_STATUS_H
#define GAIT_STM32F103_STATUS_H

#include <stdint.h>

/* ORs bits into the status word; callable from any interrupt. */
void status_raise(uint32_t bits);
/* Every bit raised since boot. */
uint32_t status_read(void);

#endif
