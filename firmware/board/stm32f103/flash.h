/* The table banks in flash: page erase and half-word programming (flash.c); the board.h functions
 * board_flash_* are implemented there. */
#ifndef GAIT_STM32F103_FLASH_H
#define GAIT_STM32F103_FLASH_H

#include "clock.h"

/* Takes the CPU clock the flash timeouts are counted at. Before it, every flash operation times out. */
void flash_setup(const clock_tree_t *tree);

#endif
