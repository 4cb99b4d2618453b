/* board.h's flash banks on the STM32F103RE: page erase and half-word programming through the flash
 * program/erase controller (RM0008 §3.3.3, PM0075 §2.3-2.4 and §3), registers named as there.
 *
 * Every operation unlocks FLASH_CR, runs, waits for FLASH_SR.BSY with a timeout, checks PGERR and
 * WRPRTERR, reads the result back, and locks FLASH_CR again, so a stray store between two calls
 * cannot program anything. Addresses are checked twice: the (bank, offset) pair against the bank size,
 * then the computed address against the banks' region from the linker script. The code runs from the
 * same flash, so the CPU stalls on instruction fetch while the controller is busy; that is why the core
 * never writes flash while walking. */
#include "flash.h"

#include <stdint.h>

#include "board.h"
#include "cm530.h"
#include "wait.h"

/* Datasheet (STM32F103xC/D/E, table "Flash memory characteristics"): t_prog 40..70 us, t_ERASE
 * 20..40 ms. The timeouts allow more than twice the maximum, and stay well under the watchdog's 0.5 s. */
#define FLASH_PROGRAM_TIMEOUT_US 1000u
#define FLASH_ERASE_TIMEOUT_US 100000u
#define FLASH_SR_ERRORS (FLASH_SR_PGERR | FLASH_SR_WRPRTERR)
#define HSI_READY_TIMEOUT_US 1000u /* datasheet t_SU(HSI): a few microseconds */

/* The AHB (CPU) clock, for timeouts counted in poll loops. */
static uint32_t hclk_hz;

void flash_setup(const clock_tree_t *tree) { hclk_hz = tree->hclk_hz; }

/* Placed by cm530_app.ld: the two banks, back to back, after the code region. */
extern const uint8_t gait_bank0_base[];
extern const uint8_t gait_bank1_base[];
extern const uint8_t gait_banks_end[];

static const uint8_t *bank_base(uint8_t bank) {
  if (bank == 0u) return gait_bank0_base;
  if (bank == 1u) return gait_bank1_base;
  return NULL;
}

const uint8_t *board_flash_bank(uint8_t bank) { return bank_base(bank); }

/* The address of (bank, offset), or 0 if it is not inside a bank or not aligned. */
static uintptr_t bank_address(uint8_t bank, uint32_t offset, uint32_t alignment) {
  const uint8_t *base = bank_base(bank);
  if (base == NULL || offset >= BOARD_BANK_BYTES || offset % alignment != 0u) return 0u;
  uintptr_t address = (uintptr_t)base + offset;
  /* Second line of defence: whatever the arithmetic above says, nothing outside the banks. */
  if (address < (uintptr_t)gait_bank0_base || address >= (uintptr_t)gait_banks_end) return 0u;
  return address;
}

static bool flash_unlock(void) {
  if (FLASH->CR & FLASH_CR_LOCK) {
    FLASH->KEYR = FLASH_KEYR_KEY1;
    FLASH->KEYR = FLASH_KEYR_KEY2;
  }
  return (FLASH->CR & FLASH_CR_LOCK) == 0u;
}

/* Waits for the operation selected by `mode` (FLASH_CR_PG or FLASH_CR_PER) to end, then ends the mode
 * and locks. */
static board_flash_result_t flash_finish(uint32_t mode, uint32_t timeout_us) {
  bool idle = wait_flag(&FLASH->SR, FLASH_SR_BSY, 0u, WAIT_LOOPS(timeout_us, hclk_hz));
  uint32_t sr = FLASH->SR;
  FLASH->SR = FLASH_SR_EOP | FLASH_SR_ERRORS; /* write 1 to clear */
  FLASH->CR &= ~mode;
  FLASH->CR |= FLASH_CR_LOCK;
  if (!idle) return BOARD_FLASH_ERR_TIMEOUT;
  if (sr & FLASH_SR_WRPRTERR) return BOARD_FLASH_ERR_PROTECT;
  if (sr & FLASH_SR_PGERR) return BOARD_FLASH_ERR_PROGRAM;
  return BOARD_FLASH_OK;
}

/* Common start: the HSI running, idle controller, no stale flags, unlocked. */
static board_flash_result_t flash_start(void) {
  /* PM0075 §2.3: the program/erase controller is clocked by the HSI, which must be on (clock.c leaves it
   * on; this only matters if something turned it off). */
  if (!(RCC->CR & RCC_CR_HSIRDY)) {
    RCC->CR |= RCC_CR_HSION;
    if (!wait_flag(&RCC->CR, RCC_CR_HSIRDY, RCC_CR_HSIRDY, WAIT_LOOPS(HSI_READY_TIMEOUT_US, hclk_hz)))
      return BOARD_FLASH_ERR_TIMEOUT;
  }
  if (!wait_flag(&FLASH->SR, FLASH_SR_BSY, 0u, WAIT_LOOPS(FLASH_ERASE_TIMEOUT_US, hclk_hz)))
    return BOARD_FLASH_ERR_TIMEOUT;
  FLASH->SR = FLASH_SR_EOP | FLASH_SR_ERRORS;
  if (!flash_unlock()) return BOARD_FLASH_ERR_LOCKED;
  return BOARD_FLASH_OK;
}

board_flash_result_t board_flash_erase_page(uint8_t bank, uint32_t offset) {
  uintptr_t address = bank_address(bank, offset, BOARD_FLASH_PAGE_BYTES);
  if (address == 0u) return BOARD_FLASH_ERR_ADDRESS;
  board_flash_result_t result = flash_start();
  if (result != BOARD_FLASH_OK) return result;
  FLASH->CR |= FLASH_CR_PER;
  FLASH->AR = (uint32_t)address;
  FLASH->CR |= FLASH_CR_STRT;
  result = flash_finish(FLASH_CR_PER, FLASH_ERASE_TIMEOUT_US);
  if (result != BOARD_FLASH_OK) return result;
  const volatile uint32_t *word = (const volatile uint32_t *)address;
  for (uint32_t i = 0; i < BOARD_FLASH_PAGE_BYTES / sizeof *word; ++i)
    if (word[i] != UINT32_MAX) return BOARD_FLASH_ERR_VERIFY;
  return BOARD_FLASH_OK;
}

board_flash_result_t board_flash_program(uint8_t bank, uint32_t offset, uint16_t value) {
  uintptr_t address = bank_address(bank, offset, sizeof value);
  if (address == 0u) return BOARD_FLASH_ERR_ADDRESS;
  board_flash_result_t result = flash_start();
  if (result != BOARD_FLASH_OK) return result;
  volatile uint16_t *target = (volatile uint16_t *)address;
  FLASH->CR |= FLASH_CR_PG;
  *target = value; /* PM0075 §2.3.3: one half-word store starts the programming */
  result = flash_finish(FLASH_CR_PG, FLASH_PROGRAM_TIMEOUT_US);
  if (result != BOARD_FLASH_OK) return result;
  return *target == value ? BOARD_FLASH_OK : BOARD_FLASH_ERR_VERIFY;
}
