/* ROBOTIS CM-530: the pins, clocks and memory facts of this board, and nothing else. Sources: the
 * ROBOTIS "Embedded C (CM-530)" port map and the tician/cm530 HAL, as summarised with citations in
 * ../shared/reference/cm530-and-dynamixel.md (§1). */
#ifndef GAIT_CM530_H
#define GAIT_CM530_H

#include "stm32f103_regs.h"

/* ---- Memory ------------------------------------------------------------------------------------- */
/* The ROBOTIS bootloader owns 0x08000000..0x08002FFF and jumps to the application's vectors here. The
 * linker script (cm530_app.ld) places .isr_vector at the same address and asserts it. */
#define CM530_APP_BASE 0x08003000u
_Static_assert(CM530_APP_BASE - FLASH_BASE == 0x3000u, "the bootloader keeps the first 12 KiB");

/* ---- Clocks ------------------------------------------------------------------------------------- */
#define CM530_HSE_HZ 8000000u  /* the crystal */
#define CM530_HSI_HZ 8000000u  /* the internal RC oscillator, RM0008 §7.2.2 */
#define CM530_SYSCLK_MAX_HZ 72000000u
#define CM530_PLL_MUL_HSE 9u   /* 8 MHz x 9 = 72 MHz */
#define CM530_PLL_MUL_HSI 16u  /* HSI/2 = 4 MHz x 16 = 64 MHz, the fastest the HSI path allows */
#define CM530_PCLK1_MAX_HZ 36000000u /* APB1 limit: AHB/2 at 72 MHz */

/* ---- Pins --------------------------------------------------------------------------------------- */
/* LEDs, all active low ("5V -> LED -> resistor -> pin"). */
#define CM530_LED_POWER_PORT GPIOC
#define CM530_LED_POWER_PIN 13u
#define CM530_LED_TXD_PORT GPIOC
#define CM530_LED_TXD_PIN 14u
#define CM530_LED_RXD_PORT GPIOC
#define CM530_LED_RXD_PIN 15u
#define CM530_LED_AUX_PORT GPIOB
#define CM530_LED_AUX_PIN 12u
#define CM530_LED_MANAGE_PORT GPIOB
#define CM530_LED_MANAGE_PIN 13u
#define CM530_LED_PROGRAM_PORT GPIOB
#define CM530_LED_PROGRAM_PIN 14u
#define CM530_LED_PLAY_PORT GPIOB
#define CM530_LED_PLAY_PIN 15u

/* Buzzer on PA6 (SIG_BUZZER). PA6 is TIM3_CH1 without remapping, so the tone is hardware PWM; the
 * ROBOTIS examples bit-bang the pin instead, so PWM on this circuit is not confirmed by a source. */
#define CM530_BUZZER_PORT GPIOA
#define CM530_BUZZER_PIN 6u
/* TIM3 counts at 1 MHz; at 100 Hz..10 kHz that leaves 100..10000 counts per period. */
#define CM530_BUZZER_COUNT_HZ 1000000u

/* Buttons, active low with pull-ups; a pressed button reads 0. */
#define CM530_SW_RIGHT_PORT GPIOA
#define CM530_SW_RIGHT_PIN 14u
#define CM530_SW_LEFT_PORT GPIOA
#define CM530_SW_LEFT_PIN 15u
#define CM530_SW_DOWN_PORT GPIOC
#define CM530_SW_DOWN_PIN 10u
#define CM530_SW_UP_PORT GPIOC
#define CM530_SW_UP_PIN 11u
#define CM530_SW_START_PORT GPIOB
#define CM530_SW_START_PIN 3u

/* Dynamixel bus: USART1 remapped to PB6/PB7, through a buffer whose two enables pick the direction.
 * Idle is receive: ENABLE_TX low, ENABLE_RX high. */
#define CM530_DXL_USART USART1
#define CM530_DXL_IRQ IRQ_USART1
#define CM530_DXL_BAUD 1000000u
#define CM530_DXL_DIR_PORT GPIOB
#define CM530_DXL_ENABLE_TX_PIN 4u
#define CM530_DXL_ENABLE_RX_PIN 5u
#define CM530_DXL_TXD_PIN 6u
#define CM530_DXL_RXD_PIN 7u

/* PC link: USART3 on PB10/PB11, 57600 8N1 as the RoboPlus tools expect. */
#define CM530_PC_USART USART3
#define CM530_PC_IRQ IRQ_USART3
#define CM530_PC_BAUD 57600u
#define CM530_PC_PORT GPIOB
#define CM530_PC_TXD_PIN 10u
#define CM530_PC_RXD_PIN 11u

/* Analog: a 74HC4052 routes external ports 1..3 to SIG_ADC0 (PC0, ADC12_IN10) and ports 4..6 to
 * SIG_ADC1 (PA5, ADC12_IN5); SELECT0/SELECT1 (PC1/PC2) pick the pair. The battery divider is on PC3
 * (ADC12_IN13). ROBOTIS reads SIG_ADC1 with ADC2; any of these inputs is readable by ADC1 too, which is
 * all this board uses. The GS-12 gyro sits on port 3 (X) and port 4 (Y) in the Premium kit. */
#define CM530_ADC_SELECT_PORT GPIOC
#define CM530_ADC_SELECT0_PIN 1u
#define CM530_ADC_SELECT1_PIN 2u
#define CM530_SIG_ADC0_PORT GPIOC
#define CM530_SIG_ADC0_PIN 0u
#define CM530_SIG_ADC0_CHANNEL 10u
#define CM530_SIG_ADC1_PORT GPIOA
#define CM530_SIG_ADC1_PIN 5u
#define CM530_SIG_ADC1_CHANNEL 5u
#define CM530_VDD_VOLT_PORT GPIOC
#define CM530_VDD_VOLT_PIN 3u
#define CM530_VDD_VOLT_CHANNEL 13u
/* Mux select values: bit 0 drives SELECT0, bit 1 SELECT1. */
#define CM530_MUX_SELECT0_BIT 0x1u
#define CM530_MUX_SELECT1_BIT 0x2u
#define CM530_MUX_PORT3 CM530_MUX_SELECT1_BIT /* SELECT0 = 0, SELECT1 = 1: SIG_ADC0 reads port 3 */
#define CM530_MUX_PORT4 0x0u                  /* SELECT0 = 0, SELECT1 = 0: SIG_ADC1 reads port 4 */

#endif
