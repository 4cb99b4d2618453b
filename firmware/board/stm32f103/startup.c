/* Start-up of the CM-530 application: the vector table at 0x08003000 and the reset handler.
 *
 * The ROBOTIS bootloader owns the first 12 KiB of flash and jumps to the reset vector here. It may jump
 * with interrupts enabled, its own vector table in VTOR, its stack pointer and peripherals running, so
 * the reset handler trusts none of that: it masks interrupts, loads our stack pointer, points VTOR at our
 * table, disables and clears every NVIC interrupt, stops SysTick, sets up .data and .bss, and calls
 * main. board_init unmasks interrupts once the drivers are ready. */
#include <stdint.h>

#include "cm530.h"

/* Linker-script symbols (cm530_app.ld). */
extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern uint32_t __stack_top[];

int main(void);
void Reset_Handler(void);
void reset_continue(void);

/* Unhandled exceptions and interrupts stop here; the watchdog then resets the board. */
void Default_Handler(void);
void Default_Handler(void) {
  for (;;) {
  }
}

#define HANDLER(name) void name(void) __attribute__((weak, alias("Default_Handler")))
HANDLER(NMI_Handler);
HANDLER(HardFault_Handler);
HANDLER(MemManage_Handler);
HANDLER(BusFault_Handler);
HANDLER(UsageFault_Handler);
HANDLER(SVC_Handler);
HANDLER(DebugMon_Handler);
HANDLER(PendSV_Handler);
HANDLER(SysTick_Handler);
HANDLER(WWDG_IRQHandler);
HANDLER(PVD_IRQHandler);
HANDLER(TAMPER_IRQHandler);
HANDLER(RTC_IRQHandler);
HANDLER(FLASH_IRQHandler);
HANDLER(RCC_IRQHandler);
HANDLER(EXTI0_IRQHandler);
HANDLER(EXTI1_IRQHandler);
HANDLER(EXTI2_IRQHandler);
HANDLER(EXTI3_IRQHandler);
HANDLER(EXTI4_IRQHandler);
HANDLER(DMA1_Channel1_IRQHandler);
HANDLER(DMA1_Channel2_IRQHandler);
HANDLER(DMA1_Channel3_IRQHandler);
HANDLER(DMA1_Channel4_IRQHandler);
HANDLER(DMA1_Channel5_IRQHandler);
HANDLER(DMA1_Channel6_IRQHandler);
HANDLER(DMA1_Channel7_IRQHandler);
HANDLER(ADC1_2_IRQHandler);
HANDLER(USB_HP_CAN_TX_IRQHandler);
HANDLER(USB_LP_CAN_RX0_IRQHandler);
HANDLER(CAN_RX1_IRQHandler);
HANDLER(CAN_SCE_IRQHandler);
HANDLER(EXTI9_5_IRQHandler);
HANDLER(TIM1_BRK_IRQHandler);
HANDLER(TIM1_UP_IRQHandler);
HANDLER(TIM1_TRG_COM_IRQHandler);
HANDLER(TIM1_CC_IRQHandler);
HANDLER(TIM2_IRQHandler);
HANDLER(TIM3_IRQHandler);
HANDLER(TIM4_IRQHandler);
HANDLER(I2C1_EV_IRQHandler);
HANDLER(I2C1_ER_IRQHandler);
HANDLER(I2C2_EV_IRQHandler);
HANDLER(I2C2_ER_IRQHandler);
HANDLER(SPI1_IRQHandler);
HANDLER(SPI2_IRQHandler);
HANDLER(USART1_IRQHandler);
HANDLER(USART2_IRQHandler);
HANDLER(USART3_IRQHandler);
HANDLER(EXTI15_10_IRQHandler);
HANDLER(RTCAlarm_IRQHandler);
HANDLER(USBWakeUp_IRQHandler);
HANDLER(TIM8_BRK_IRQHandler);
HANDLER(TIM8_UP_IRQHandler);
HANDLER(TIM8_TRG_COM_IRQHandler);
HANDLER(TIM8_CC_IRQHandler);
HANDLER(ADC3_IRQHandler);
HANDLER(FSMC_IRQHandler);
HANDLER(SDIO_IRQHandler);
HANDLER(TIM5_IRQHandler);
HANDLER(SPI3_IRQHandler);
HANDLER(UART4_IRQHandler);
HANDLER(UART5_IRQHandler);
HANDLER(TIM6_IRQHandler);
HANDLER(TIM7_IRQHandler);
HANDLER(DMA2_Channel1_IRQHandler);
HANDLER(DMA2_Channel2_IRQHandler);
HANDLER(DMA2_Channel3_IRQHandler);
HANDLER(DMA2_Channel4_5_IRQHandler);

/* Entry 0 is the initial stack pointer, the rest are handlers: a union keeps both types honest. */
typedef union {
  void (*handler)(void);
  const void *stack_top;
} vector_t;

#define CORTEX_M3_EXCEPTIONS 16u
#define VECTOR_COUNT (CORTEX_M3_EXCEPTIONS + IRQ_COUNT)
#define VECTOR_TABLE_BYTES (VECTOR_COUNT * sizeof(vector_t))
/* VTOR wants the table aligned to its size rounded up to a power of two: 76 words -> 512 bytes. */
#define VECTOR_TABLE_ALIGN 512u
_Static_assert(sizeof(vector_t) == sizeof(uint32_t), "a vector is one word");
_Static_assert(VECTOR_TABLE_BYTES <= VECTOR_TABLE_ALIGN && VECTOR_TABLE_BYTES > VECTOR_TABLE_ALIGN / 2u,
               "VECTOR_TABLE_ALIGN is the table size rounded up to a power of two");
_Static_assert(CM530_APP_BASE % VECTOR_TABLE_ALIGN == 0u, "the bootloader's app address can hold a vector table");
_Static_assert(VECTOR_TABLE_ALIGN >= SCB_VTOR_ALIGN_MIN, "VTOR minimum alignment");

#define IRQ_VECTOR(irq) (CORTEX_M3_EXCEPTIONS + (irq))

/* Every entry is designated, so a missing handler leaves only its own slot empty and a repeated one
 * is an -Woverride-init error; the IRQ numbers are RM0008 Table 63's (stm32f103_regs.h). */
__attribute__((section(".isr_vector"), used)) const vector_t vector_table[VECTOR_COUNT] = {
    /* Cortex-M3 exceptions 0..15 at their architectural numbers (PM0056 §2.3.4, Table 17). */
    [0] = {.stack_top = __stack_top},
    [1] = {.handler = Reset_Handler},
    [2] = {.handler = NMI_Handler},
    [3] = {.handler = HardFault_Handler},
    [4] = {.handler = MemManage_Handler},
    [5] = {.handler = BusFault_Handler},
    [6] = {.handler = UsageFault_Handler},
    /* 7..10 reserved */
    [11] = {.handler = SVC_Handler},
    [12] = {.handler = DebugMon_Handler},
    /* 13 reserved */
    [14] = {.handler = PendSV_Handler},
    [SCB_EXCEPTION_SYSTICK] = {.handler = SysTick_Handler},
    [IRQ_VECTOR(IRQ_WWDG)] = {.handler = WWDG_IRQHandler},
    [IRQ_VECTOR(IRQ_PVD)] = {.handler = PVD_IRQHandler},
    [IRQ_VECTOR(IRQ_TAMPER)] = {.handler = TAMPER_IRQHandler},
    [IRQ_VECTOR(IRQ_RTC)] = {.handler = RTC_IRQHandler},
    [IRQ_VECTOR(IRQ_FLASH)] = {.handler = FLASH_IRQHandler},
    [IRQ_VECTOR(IRQ_RCC)] = {.handler = RCC_IRQHandler},
    [IRQ_VECTOR(IRQ_EXTI0)] = {.handler = EXTI0_IRQHandler},
    [IRQ_VECTOR(IRQ_EXTI1)] = {.handler = EXTI1_IRQHandler},
    [IRQ_VECTOR(IRQ_EXTI2)] = {.handler = EXTI2_IRQHandler},
    [IRQ_VECTOR(IRQ_EXTI3)] = {.handler = EXTI3_IRQHandler},
    [IRQ_VECTOR(IRQ_EXTI4)] = {.handler = EXTI4_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA1_CHANNEL1)] = {.handler = DMA1_Channel1_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA1_CHANNEL2)] = {.handler = DMA1_Channel2_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA1_CHANNEL3)] = {.handler = DMA1_Channel3_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA1_CHANNEL4)] = {.handler = DMA1_Channel4_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA1_CHANNEL5)] = {.handler = DMA1_Channel5_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA1_CHANNEL6)] = {.handler = DMA1_Channel6_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA1_CHANNEL7)] = {.handler = DMA1_Channel7_IRQHandler},
    [IRQ_VECTOR(IRQ_ADC1_2)] = {.handler = ADC1_2_IRQHandler},
    [IRQ_VECTOR(IRQ_USB_HP_CAN_TX)] = {.handler = USB_HP_CAN_TX_IRQHandler},
    [IRQ_VECTOR(IRQ_USB_LP_CAN_RX0)] = {.handler = USB_LP_CAN_RX0_IRQHandler},
    [IRQ_VECTOR(IRQ_CAN_RX1)] = {.handler = CAN_RX1_IRQHandler},
    [IRQ_VECTOR(IRQ_CAN_SCE)] = {.handler = CAN_SCE_IRQHandler},
    [IRQ_VECTOR(IRQ_EXTI9_5)] = {.handler = EXTI9_5_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM1_BRK)] = {.handler = TIM1_BRK_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM1_UP)] = {.handler = TIM1_UP_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM1_TRG_COM)] = {.handler = TIM1_TRG_COM_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM1_CC)] = {.handler = TIM1_CC_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM2)] = {.handler = TIM2_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM3)] = {.handler = TIM3_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM4)] = {.handler = TIM4_IRQHandler},
    [IRQ_VECTOR(IRQ_I2C1_EV)] = {.handler = I2C1_EV_IRQHandler},
    [IRQ_VECTOR(IRQ_I2C1_ER)] = {.handler = I2C1_ER_IRQHandler},
    [IRQ_VECTOR(IRQ_I2C2_EV)] = {.handler = I2C2_EV_IRQHandler},
    [IRQ_VECTOR(IRQ_I2C2_ER)] = {.handler = I2C2_ER_IRQHandler},
    [IRQ_VECTOR(IRQ_SPI1)] = {.handler = SPI1_IRQHandler},
    [IRQ_VECTOR(IRQ_SPI2)] = {.handler = SPI2_IRQHandler},
    [IRQ_VECTOR(IRQ_USART1)] = {.handler = USART1_IRQHandler},
    [IRQ_VECTOR(IRQ_USART2)] = {.handler = USART2_IRQHandler},
    [IRQ_VECTOR(IRQ_USART3)] = {.handler = USART3_IRQHandler},
    [IRQ_VECTOR(IRQ_EXTI15_10)] = {.handler = EXTI15_10_IRQHandler},
    [IRQ_VECTOR(IRQ_RTCALARM)] = {.handler = RTCAlarm_IRQHandler},
    [IRQ_VECTOR(IRQ_USBWAKEUP)] = {.handler = USBWakeUp_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM8_BRK)] = {.handler = TIM8_BRK_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM8_UP)] = {.handler = TIM8_UP_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM8_TRG_COM)] = {.handler = TIM8_TRG_COM_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM8_CC)] = {.handler = TIM8_CC_IRQHandler},
    [IRQ_VECTOR(IRQ_ADC3)] = {.handler = ADC3_IRQHandler},
    [IRQ_VECTOR(IRQ_FSMC)] = {.handler = FSMC_IRQHandler},
    [IRQ_VECTOR(IRQ_SDIO)] = {.handler = SDIO_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM5)] = {.handler = TIM5_IRQHandler},
    [IRQ_VECTOR(IRQ_SPI3)] = {.handler = SPI3_IRQHandler},
    [IRQ_VECTOR(IRQ_UART4)] = {.handler = UART4_IRQHandler},
    [IRQ_VECTOR(IRQ_UART5)] = {.handler = UART5_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM6)] = {.handler = TIM6_IRQHandler},
    [IRQ_VECTOR(IRQ_TIM7)] = {.handler = TIM7_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA2_CHANNEL1)] = {.handler = DMA2_Channel1_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA2_CHANNEL2)] = {.handler = DMA2_Channel2_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA2_CHANNEL3)] = {.handler = DMA2_Channel3_IRQHandler},
    [IRQ_VECTOR(IRQ_DMA2_CHANNEL4_5)] = {.handler = DMA2_Channel4_5_IRQHandler},
};
_Static_assert(sizeof vector_table / sizeof vector_table[0] == VECTOR_COUNT, "one vector per exception and IRQ");

/* First instructions after the bootloader's jump: mask interrupts and load our stack pointer before any
 * C code uses the stack. Naked, because a C prologue would already push to the old stack. */
__attribute__((naked, noreturn)) void Reset_Handler(void) {
  __asm volatile(
      "cpsid i\n\t"
      "ldr r0, =__stack_top\n\t"
      "msr msp, r0\n\t"
      "b reset_continue\n\t");
}

#define NVIC_REGS_USED ((IRQ_COUNT + NVIC_IRQS_PER_REG - 1u) / NVIC_IRQS_PER_REG)

__attribute__((noreturn, used)) void reset_continue(void) {
  SCB->VTOR = CM530_APP_BASE;
  cpu_dsb();
  cpu_isb();
  for (uint32_t i = 0; i < NVIC_REGS_USED; ++i) {
    NVIC->ICER[i] = UINT32_MAX;
    NVIC->ICPR[i] = UINT32_MAX;
  }
  STK->CTRL = 0;
  SCB->ICSR = SCB_ICSR_PENDSTCLR;

  for (uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (uint32_t *dst = __bss_start; dst < __bss_end;) *dst++ = 0u;

  (void)main();
  for (;;) {
  }
}
