/* ADC1 and the analog mux: gyro ports 3/4 and the battery, sampled in the background (adc.c); the
 * board.h function board_adc_read is implemented there. */
#ifndef GAIT_STM32F103_ADC_H
#define GAIT_STM32F103_ADC_H

#include <stdint.h>

void adc_setup(void);
/* Called from the SysTick handler with the tick count (SysTick interrupts since boot), which also dates
 * the samples: starts one burst of conversions. */
void adc_on_tick(uint32_t tick);

void ADC1_2_IRQHandler(void);

#endif
