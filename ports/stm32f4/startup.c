// Start-up of the STM32F407 image: the vector table (the 16 ARMv7-M system exceptions and the 82 device
// interrupts of RM0090 table 61, by name) and the reset handler. C rather than C++ because the reset
// handler calls main(), which ISO C++ forbids.
//
// At reset the core loads the main stack pointer from word 0 of the table and jumps to word 1, in
// thread mode, privileged, with the FPU disabled, on the 16 MHz HSI; crt0 is not linked
// (-nostartfiles), so everything the C and C++ run-times do before main() is done here. The clock tree
// is main's first call (clock_tree.cpp), not this file's: the copy loops below run on the reset clock.
#include <stdint.h>

// Defined by the linker script (stm32f4.ld); only their addresses mean something.
extern uint32_t __stack_top[];
extern uint32_t __data_load[];
extern uint32_t __data_start[];
extern uint32_t __data_end[];
extern uint32_t __bss_start[];
extern uint32_t __bss_end[];
typedef void (*Constructor)(void);
extern const Constructor __init_array_start[];
extern const Constructor __init_array_end[];

int main(void);
void Reset_Handler(void);
// fault_record.cpp: records which exception came (IPSR) and resets the chip.
void sixdof_stm32f4_unexpected_exception(void) __attribute__((noreturn));

// Every exception or interrupt without a handler of its own lands here: the outputs must not keep
// running on whatever state the code was in, so it is recorded as an unexpected exception (reported at
// the next boot) and the chip resets, which leaves the CAN controller off the bus until main starts it.
void Default_Handler(void) { sixdof_stm32f4_unexpected_exception(); }

#define SIXDOF_WEAK(name) void name(void) __attribute__((weak, alias("Default_Handler")))
// System exceptions. HardFault_Handler and NMI_Handler are fault_record.cpp's.
SIXDOF_WEAK(NMI_Handler);
SIXDOF_WEAK(HardFault_Handler);
SIXDOF_WEAK(MemManage_Handler);  // not enabled in SHCSR: these three escalate to HardFault
SIXDOF_WEAK(BusFault_Handler);
SIXDOF_WEAK(UsageFault_Handler);
SIXDOF_WEAK(SVC_Handler);
SIXDOF_WEAK(DebugMon_Handler);
SIXDOF_WEAK(PendSV_Handler);
SIXDOF_WEAK(SysTick_Handler);
// Device interrupts 0..81.
SIXDOF_WEAK(WWDG_IRQHandler);
SIXDOF_WEAK(PVD_IRQHandler);
SIXDOF_WEAK(TAMP_STAMP_IRQHandler);
SIXDOF_WEAK(RTC_WKUP_IRQHandler);
SIXDOF_WEAK(FLASH_IRQHandler);
SIXDOF_WEAK(RCC_IRQHandler);
SIXDOF_WEAK(EXTI0_IRQHandler);
SIXDOF_WEAK(EXTI1_IRQHandler);
SIXDOF_WEAK(EXTI2_IRQHandler);
SIXDOF_WEAK(EXTI3_IRQHandler);
SIXDOF_WEAK(EXTI4_IRQHandler);
SIXDOF_WEAK(DMA1_Stream0_IRQHandler);
SIXDOF_WEAK(DMA1_Stream1_IRQHandler);
SIXDOF_WEAK(DMA1_Stream2_IRQHandler);
SIXDOF_WEAK(DMA1_Stream3_IRQHandler);
SIXDOF_WEAK(DMA1_Stream4_IRQHandler);
SIXDOF_WEAK(DMA1_Stream5_IRQHandler);
SIXDOF_WEAK(DMA1_Stream6_IRQHandler);
SIXDOF_WEAK(ADC_IRQHandler);
SIXDOF_WEAK(CAN1_TX_IRQHandler);
SIXDOF_WEAK(CAN1_RX0_IRQHandler);
SIXDOF_WEAK(CAN1_RX1_IRQHandler);
SIXDOF_WEAK(CAN1_SCE_IRQHandler);
SIXDOF_WEAK(EXTI9_5_IRQHandler);
SIXDOF_WEAK(TIM1_BRK_TIM9_IRQHandler);
SIXDOF_WEAK(TIM1_UP_TIM10_IRQHandler);
SIXDOF_WEAK(TIM1_TRG_COM_TIM11_IRQHandler);
SIXDOF_WEAK(TIM1_CC_IRQHandler);
SIXDOF_WEAK(TIM2_IRQHandler);
SIXDOF_WEAK(TIM3_IRQHandler);
SIXDOF_WEAK(TIM4_IRQHandler);
SIXDOF_WEAK(I2C1_EV_IRQHandler);
SIXDOF_WEAK(I2C1_ER_IRQHandler);
SIXDOF_WEAK(I2C2_EV_IRQHandler);
SIXDOF_WEAK(I2C2_ER_IRQHandler);
SIXDOF_WEAK(SPI1_IRQHandler);
SIXDOF_WEAK(SPI2_IRQHandler);
SIXDOF_WEAK(USART1_IRQHandler);
SIXDOF_WEAK(USART2_IRQHandler);
SIXDOF_WEAK(USART3_IRQHandler);
SIXDOF_WEAK(EXTI15_10_IRQHandler);
SIXDOF_WEAK(RTC_Alarm_IRQHandler);
SIXDOF_WEAK(OTG_FS_WKUP_IRQHandler);
SIXDOF_WEAK(TIM8_BRK_TIM12_IRQHandler);
SIXDOF_WEAK(TIM8_UP_TIM13_IRQHandler);
SIXDOF_WEAK(TIM8_TRG_COM_TIM14_IRQHandler);
SIXDOF_WEAK(TIM8_CC_IRQHandler);
SIXDOF_WEAK(DMA1_Stream7_IRQHandler);
SIXDOF_WEAK(FSMC_IRQHandler);
SIXDOF_WEAK(SDIO_IRQHandler);
SIXDOF_WEAK(TIM5_IRQHandler);
SIXDOF_WEAK(SPI3_IRQHandler);
SIXDOF_WEAK(UART4_IRQHandler);
SIXDOF_WEAK(UART5_IRQHandler);
SIXDOF_WEAK(TIM6_DAC_IRQHandler);
SIXDOF_WEAK(TIM7_IRQHandler);
SIXDOF_WEAK(DMA2_Stream0_IRQHandler);
SIXDOF_WEAK(DMA2_Stream1_IRQHandler);
SIXDOF_WEAK(DMA2_Stream2_IRQHandler);
SIXDOF_WEAK(DMA2_Stream3_IRQHandler);
SIXDOF_WEAK(DMA2_Stream4_IRQHandler);
SIXDOF_WEAK(ETH_IRQHandler);
SIXDOF_WEAK(ETH_WKUP_IRQHandler);
SIXDOF_WEAK(CAN2_TX_IRQHandler);
SIXDOF_WEAK(CAN2_RX0_IRQHandler);
SIXDOF_WEAK(CAN2_RX1_IRQHandler);
SIXDOF_WEAK(CAN2_SCE_IRQHandler);
SIXDOF_WEAK(OTG_FS_IRQHandler);
SIXDOF_WEAK(DMA2_Stream5_IRQHandler);
SIXDOF_WEAK(DMA2_Stream6_IRQHandler);
SIXDOF_WEAK(DMA2_Stream7_IRQHandler);
SIXDOF_WEAK(USART6_IRQHandler);
SIXDOF_WEAK(I2C3_EV_IRQHandler);
SIXDOF_WEAK(I2C3_ER_IRQHandler);
SIXDOF_WEAK(OTG_HS_EP1_OUT_IRQHandler);
SIXDOF_WEAK(OTG_HS_EP1_IN_IRQHandler);
SIXDOF_WEAK(OTG_HS_WKUP_IRQHandler);
SIXDOF_WEAK(OTG_HS_IRQHandler);
SIXDOF_WEAK(DCMI_IRQHandler);
SIXDOF_WEAK(CRYP_IRQHandler);  // STM32F415/417 only; reserved on the F405/407
SIXDOF_WEAK(HASH_RNG_IRQHandler);
SIXDOF_WEAK(FPU_IRQHandler);

typedef void (*Handler)(void);
enum { kDeviceInterrupts = 82 };

// Initial SP, exceptions 1-15, device interrupts 0-81. A struct so the stack pointer needs no cast.
struct VectorTable {
  uint32_t* initial_sp;
  Handler exceptions[15];
  Handler interrupts[kDeviceInterrupts];
};

__attribute__((section(".isr_vector"), used)) const struct VectorTable vector_table = {
    .initial_sp = __stack_top,
    .exceptions =
        {
            Reset_Handler,       // 1
            NMI_Handler,         // 2
            HardFault_Handler,   // 3
            MemManage_Handler,   // 4
            BusFault_Handler,    // 5
            UsageFault_Handler,  // 6
            0,                   // 7-10 reserved
            0, 0, 0,
            SVC_Handler,       // 11
            DebugMon_Handler,  // 12
            0,                 // 13 reserved
            PendSV_Handler,    // 14
            SysTick_Handler,   // 15
        },
    .interrupts =
        {
            WWDG_IRQHandler,                // 0
            PVD_IRQHandler,                 // 1
            TAMP_STAMP_IRQHandler,          // 2
            RTC_WKUP_IRQHandler,            // 3
            FLASH_IRQHandler,               // 4
            RCC_IRQHandler,                 // 5
            EXTI0_IRQHandler,               // 6
            EXTI1_IRQHandler,               // 7
            EXTI2_IRQHandler,               // 8
            EXTI3_IRQHandler,               // 9
            EXTI4_IRQHandler,               // 10
            DMA1_Stream0_IRQHandler,        // 11
            DMA1_Stream1_IRQHandler,        // 12
            DMA1_Stream2_IRQHandler,        // 13
            DMA1_Stream3_IRQHandler,        // 14
            DMA1_Stream4_IRQHandler,        // 15
            DMA1_Stream5_IRQHandler,        // 16
            DMA1_Stream6_IRQHandler,        // 17
            ADC_IRQHandler,                 // 18
            CAN1_TX_IRQHandler,             // 19
            CAN1_RX0_IRQHandler,            // 20
            CAN1_RX1_IRQHandler,            // 21
            CAN1_SCE_IRQHandler,            // 22
            EXTI9_5_IRQHandler,             // 23
            TIM1_BRK_TIM9_IRQHandler,       // 24
            TIM1_UP_TIM10_IRQHandler,       // 25
            TIM1_TRG_COM_TIM11_IRQHandler,  // 26
            TIM1_CC_IRQHandler,             // 27
            TIM2_IRQHandler,                // 28
            TIM3_IRQHandler,                // 29
            TIM4_IRQHandler,                // 30
            I2C1_EV_IRQHandler,             // 31
            I2C1_ER_IRQHandler,             // 32
            I2C2_EV_IRQHandler,             // 33
            I2C2_ER_IRQHandler,             // 34
            SPI1_IRQHandler,                // 35
            SPI2_IRQHandler,                // 36
            USART1_IRQHandler,              // 37
            USART2_IRQHandler,              // 38
            USART3_IRQHandler,              // 39
            EXTI15_10_IRQHandler,           // 40
            RTC_Alarm_IRQHandler,           // 41
            OTG_FS_WKUP_IRQHandler,         // 42
            TIM8_BRK_TIM12_IRQHandler,      // 43
            TIM8_UP_TIM13_IRQHandler,       // 44
            TIM8_TRG_COM_TIM14_IRQHandler,  // 45
            TIM8_CC_IRQHandler,             // 46
            DMA1_Stream7_IRQHandler,        // 47
            FSMC_IRQHandler,                // 48
            SDIO_IRQHandler,                // 49
            TIM5_IRQHandler,                // 50
            SPI3_IRQHandler,                // 51
            UART4_IRQHandler,               // 52
            UART5_IRQHandler,               // 53
            TIM6_DAC_IRQHandler,            // 54
            TIM7_IRQHandler,                // 55
            DMA2_Stream0_IRQHandler,        // 56
            DMA2_Stream1_IRQHandler,        // 57
            DMA2_Stream2_IRQHandler,        // 58
            DMA2_Stream3_IRQHandler,        // 59
            DMA2_Stream4_IRQHandler,        // 60
            ETH_IRQHandler,                 // 61
            ETH_WKUP_IRQHandler,            // 62
            CAN2_TX_IRQHandler,             // 63
            CAN2_RX0_IRQHandler,            // 64
            CAN2_RX1_IRQHandler,            // 65
            CAN2_SCE_IRQHandler,            // 66
            OTG_FS_IRQHandler,              // 67
            DMA2_Stream5_IRQHandler,        // 68
            DMA2_Stream6_IRQHandler,        // 69
            DMA2_Stream7_IRQHandler,        // 70
            USART6_IRQHandler,              // 71
            I2C3_EV_IRQHandler,             // 72
            I2C3_ER_IRQHandler,             // 73
            OTG_HS_EP1_OUT_IRQHandler,      // 74
            OTG_HS_EP1_IN_IRQHandler,       // 75
            OTG_HS_WKUP_IRQHandler,         // 76
            OTG_HS_IRQHandler,              // 77
            DCMI_IRQHandler,                // 78
            CRYP_IRQHandler,                // 79
            HASH_RNG_IRQHandler,            // 80
            FPU_IRQHandler,                 // 81
        },
};
// 16 + 82 words; the table must not be shorter (a missing entry would read the code after it).
_Static_assert(sizeof vector_table == 4u * (16u + kDeviceInterrupts), "98 vector-table words");

// Coprocessor Access Control Register (ARMv7-M System Control Block).
#define SIXDOF_CPACR (*(volatile uint32_t*)0xE000ED88u)
#define SIXDOF_CPACR_CP10_CP11_FULL (0xFu << 20)

void Reset_Handler(void) {
  // The FPU first: the code is built for the hard-float ABI, so the compiler may use an FPU register
  // anywhere (even in the copy loops below), and with CP10/CP11 disabled that is a UsageFault.
  // DSB makes the write complete, ISB makes the following instructions see it.
  SIXDOF_CPACR |= SIXDOF_CPACR_CP10_CP11_FULL;
  __asm__ volatile("dsb\n\tisb" ::: "memory");

  const uint32_t* from = __data_load;
  // cppcheck-suppress comparePointers ; the linker script sets both symbols around one region
  for (uint32_t* to = __data_start; to < __data_end;) {
    *to++ = *from++;
  }
  // cppcheck-suppress comparePointers ; the linker script sets both symbols around one region
  for (uint32_t* to = __bss_start; to < __bss_end;) {
    *to++ = 0;
  }
  // .noinit (the fault record) is neither: it keeps what the last run left there.
  for (const Constructor* ctor = __init_array_start; ctor < __init_array_end; ++ctor) {
    (*ctor)();
  }

  main();
  Default_Handler();  // main() never returns; if it does, that is unexpected too
}
