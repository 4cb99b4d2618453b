/* Background analog sampling for the gyro (external ports 3 and 4) and the battery (PC3), on ADC1.
 *
 * Port 3 reaches the ADC through the 74HC4052 only with SELECT=(0,1) (on SIG_ADC0, PC0) and port 4 only
 * with SELECT=(0,0) (on SIG_ADC1, PA5), so the axes need two mux settings and are converted in
 * alternate ticks. ADC1 alone reads all three pins (they are ADC12_IN10, ADC12_IN5 and ADC12_IN13), so
 * ADC2 stays unused; QEMU's STM32F100 has no ADC2 at all and faults on its address. Per tick:
 *   burst X (mux on port 3): channel 10 -> GYRO_X, then channel 13 -> BATTERY, then mux to port 4
 *   burst Y (mux on port 4): channel 5  -> GYRO_Y, then mux to port 3
 * The SysTick handler starts a burst; the end-of-conversion handler stores each result, chains the next
 * conversion, and switches the mux only after the burst's last one, so the mux settles for most of a
 * tick before it is sampled again (tician waits 5 us). Each gyro axis is sampled every second tick
 * (62.5..250 Hz). A sample older than a few ticks is reported as missing: that is what a dead ADC looks
 * like, and what QEMU (whose ADC reads 0 and never converts) shows. */
#include "adc.h"

#include <stdbool.h>

#include "board.h"
#include "cm530.h"
#include "gpio.h"
#include "irq_time.h"
#include "nvic.h"
#include "wait.h"

#define ADC_STABILISE_US 1u              /* tSTAB after ADON, datasheet */
#define ADC_CALIBRATION_TIMEOUT_US 1000u /* calibration takes 83 ADC cycles: 7 us at 12 MHz */
#define ADC_FRESH_TICKS 4u               /* a sample older than this is stale */
#define ADC_BURST_TIMEOUT_TICKS 2u       /* a burst takes ~60 us; one still running this long is lost */

typedef struct {
  uint8_t channel;    /* ADC1 input */
  uint8_t sample;     /* board_adc_t it feeds */
  bool last_in_burst; /* after it: switch the mux to mux_after and wait for the next tick */
  uint8_t mux_after;
} adc_step_t;

static const adc_step_t steps[] = {
    {CM530_SIG_ADC0_CHANNEL, BOARD_ADC_GYRO_X, false, 0u},
    {CM530_VDD_VOLT_CHANNEL, BOARD_ADC_BATTERY, true, CM530_MUX_PORT4},
    {CM530_SIG_ADC1_CHANNEL, BOARD_ADC_GYRO_Y, true, CM530_MUX_PORT3},
};
#define STEP_COUNT (sizeof steps / sizeof steps[0])

static volatile uint16_t samples[BOARD_ADC_COUNT];
static volatile uint32_t sample_tick[BOARD_ADC_COUNT];
static volatile bool sample_seen[BOARD_ADC_COUNT];
static volatile uint32_t step;         /* the conversion running or next to run */
static volatile bool converting;
static volatile uint32_t burst_started; /* tick count when the running burst started */
static volatile uint32_t tick_count;    /* SysTick interrupts since boot, as adc_on_tick last had it */

static void mux_select(uint32_t select) {
  const uint32_t select0 = 1u << CM530_ADC_SELECT0_PIN, select1 = 1u << CM530_ADC_SELECT1_PIN;
  uint32_t set = 0, reset = 0;
  if (select & CM530_MUX_SELECT0_BIT) set |= select0;
  else reset |= select0;
  if (select & CM530_MUX_SELECT1_BIT) set |= select1;
  else reset |= select1;
  CM530_ADC_SELECT_PORT->BSRR = set | (reset << GPIO_BSRR_BR_SHIFT);
}

static void set_sample_time(adc_t *adc, uint32_t channel, uint32_t smp) {
  volatile uint32_t *smpr = channel >= ADC_SMPR1_FIRST_CHANNEL ? &adc->SMPR1 : &adc->SMPR2;
  uint32_t shift = (channel >= ADC_SMPR1_FIRST_CHANNEL ? channel - ADC_SMPR1_FIRST_CHANNEL : channel) * ADC_SMP_BITS;
  *smpr = (*smpr & ~(ADC_SMP_239_5_CYCLES << shift)) | (smp << shift);
}

void adc_setup(void) {
  mux_select(CM530_MUX_PORT3);
  gpio_configure(CM530_ADC_SELECT_PORT, CM530_ADC_SELECT0_PIN, GPIO_CNF_OUTPUT_PUSHPULL | GPIO_MODE_OUTPUT_2MHZ);
  gpio_configure(CM530_ADC_SELECT_PORT, CM530_ADC_SELECT1_PIN, GPIO_CNF_OUTPUT_PUSHPULL | GPIO_MODE_OUTPUT_2MHZ);
  gpio_configure(CM530_SIG_ADC0_PORT, CM530_SIG_ADC0_PIN, GPIO_CNF_INPUT_ANALOG | GPIO_MODE_INPUT);
  gpio_configure(CM530_SIG_ADC1_PORT, CM530_SIG_ADC1_PIN, GPIO_CNF_INPUT_ANALOG | GPIO_MODE_INPUT);
  gpio_configure(CM530_VDD_VOLT_PORT, CM530_VDD_VOLT_PIN, GPIO_CNF_INPUT_ANALOG | GPIO_MODE_INPUT);

  /* Power-up and self-calibration (RM0008 §11.4). The waits are bounded: a dead ADC never samples,
   * and board_adc_read then says so. Software-triggered regular conversions of one channel (SQR1.L 0). */
  ADC1->CR1 = ADC_CR1_EOCIE;
  ADC1->CR2 = ADC_CR2_ADON | ADC_CR2_EXTSEL_SWSTART | ADC_CR2_EXTTRIG;
  volatile uint32_t settle = WAIT_LOOPS(ADC_STABILISE_US, CM530_SYSCLK_MAX_HZ);
  while (settle > 0u) settle = settle - 1u;
  ADC1->CR2 |= ADC_CR2_RSTCAL;
  (void)wait_flag(&ADC1->CR2, ADC_CR2_RSTCAL, 0u, WAIT_LOOPS(ADC_CALIBRATION_TIMEOUT_US, CM530_SYSCLK_MAX_HZ));
  ADC1->CR2 |= ADC_CR2_CAL;
  (void)wait_flag(&ADC1->CR2, ADC_CR2_CAL, 0u, WAIT_LOOPS(ADC_CALIBRATION_TIMEOUT_US, CM530_SYSCLK_MAX_HZ));
  /* The longest sample time: the mux output and the battery divider are high-impedance sources. */
  for (uint32_t i = 0; i < STEP_COUNT; ++i) set_sample_time(ADC1, steps[i].channel, ADC_SMP_239_5_CYCLES);
  step = 0;
  converting = false;
  nvic_enable(IRQ_ADC1_2, IRQ_LEVEL_ADC);
}

static void convert(uint32_t channel) {
  ADC1->SQR3 = (channel << ADC_SQR3_SQ1_SHIFT) & ADC_SQR3_SQ1_MASK;
  ADC1->CR2 |= ADC_CR2_SWSTART;
}

void adc_on_tick(uint32_t tick) {
  tick_count = tick;
  if (converting && tick - burst_started < ADC_BURST_TIMEOUT_TICKS) return;
  /* Idle, or a lost end-of-conversion: (re)start the burst at the current step. */
  burst_started = tick;
  converting = true;
  convert(steps[step].channel);
}

/* The end of one conversion: store it, then start the burst's next one or switch the mux. */
static void on_conversion(void) {
  if (!(ADC1->SR & ADC_SR_EOC)) return;
  const adc_step_t *done = &steps[step];
  samples[done->sample] = (uint16_t)(ADC1->DR & ADC_DR_DATA_MASK); /* reading DR clears EOC */
  sample_tick[done->sample] = tick_count;
  sample_seen[done->sample] = true;
  step = (step + 1u) % STEP_COUNT;
  if (done->last_in_burst) {
    mux_select(done->mux_after);
    converting = false;
  } else {
    convert(steps[step].channel);
  }
}

void ADC1_2_IRQHandler(void) {
  const irq_time_t begin = irq_time_begin();
  on_conversion();
  irq_time_end(begin);
}

bool board_adc_read(board_adc_t channel, uint16_t *raw12) {
  if ((unsigned)channel >= BOARD_ADC_COUNT || !sample_seen[channel]) return false;
  if (tick_count - sample_tick[channel] > ADC_FRESH_TICKS) return false;
  *raw12 = samples[channel];
  return true;
}
