// Start-up of the null board (and of any image linked with ports/null/null.ld): the Cortex-M vector
// table and the reset handler. C rather than C++ because the reset handler calls main(), which ISO C++
// forbids.
//
// At reset the core loads the main stack pointer from word 0 of the vector table and jumps to word 1,
// in thread mode, privileged, with the FPU disabled and RAM holding garbage; everything the C and C++
// run-times normally do before main() is done here (crt0 is not linked: -nostartfiles).
#include <stdint.h>

// Defined by the linker script (ports/null/null.ld); only their addresses mean something.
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

// An exception nobody handles stops here, so a debugger finds the core in a known place instead of
// running on from a garbage vector. Every handler below is a weak alias of it: a board overrides one by
// defining a function of the same name.
void Default_Handler(void) {
  for (;;) {
    __asm__ volatile("");  // a side effect, so the compiler must keep the loop
  }
}

#define SIXDOF_WEAK_HANDLER(name) void name(void) __attribute__((weak, alias("Default_Handler")))
SIXDOF_WEAK_HANDLER(NMI_Handler);
SIXDOF_WEAK_HANDLER(HardFault_Handler);
SIXDOF_WEAK_HANDLER(MemManage_Handler);
SIXDOF_WEAK_HANDLER(BusFault_Handler);
SIXDOF_WEAK_HANDLER(UsageFault_Handler);
SIXDOF_WEAK_HANDLER(SVC_Handler);
SIXDOF_WEAK_HANDLER(DebugMon_Handler);
SIXDOF_WEAK_HANDLER(PendSV_Handler);
SIXDOF_WEAK_HANDLER(SysTick_Handler);
SIXDOF_WEAK_HANDLER(IRQ_Handler);

// The device interrupts differ per chip (82 on the STM32F405/407, 32 on QEMU's mps2-an386). The null
// board enables none, but the table covers the larger of the two boards so that an interrupt enabled by
// mistake lands in Default_Handler rather than at an address read from whatever follows the table.
enum { kDeviceInterrupts = 82 };

typedef void (*Handler)(void);

#define SIXDOF_IRQ_2 IRQ_Handler, IRQ_Handler
#define SIXDOF_IRQ_10 SIXDOF_IRQ_2, SIXDOF_IRQ_2, SIXDOF_IRQ_2, SIXDOF_IRQ_2, SIXDOF_IRQ_2
#define SIXDOF_DEVICE_INTERRUPTS                                                                           \
  SIXDOF_IRQ_10, SIXDOF_IRQ_10, SIXDOF_IRQ_10, SIXDOF_IRQ_10, SIXDOF_IRQ_10, SIXDOF_IRQ_10, SIXDOF_IRQ_10, \
      SIXDOF_IRQ_10, SIXDOF_IRQ_2

// The architectural layout (ARMv7-M): initial SP, then exceptions 1-15, then the device interrupts.
// A struct rather than one array so the stack pointer needs no cast to a function pointer.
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
    .interrupts = {SIXDOF_DEVICE_INTERRUPTS},
};
_Static_assert(sizeof((Handler[]){SIXDOF_DEVICE_INTERRUPTS}) / sizeof(Handler) == kDeviceInterrupts,
               "one IRQ_Handler per device interrupt");

// Coprocessor Access Control Register (ARMv7-M System Control Block).
#define SIXDOF_CPACR (*(volatile uint32_t*)0xE000ED88u)
#define SIXDOF_CPACR_CP10_CP11_FULL (0xFu << 20)

void Reset_Handler(void) {
  // The FPU first: the code is built for the hard-float ABI, so the compiler may use an FPU register
  // anywhere (even in the copy loops below), and with CP10/CP11 disabled that is a UsageFault.
  // DSB makes the write complete, ISB makes the following instructions see it.
  SIXDOF_CPACR |= SIXDOF_CPACR_CP10_CP11_FULL;
  __asm__ volatile("dsb\n\tisb" ::: "memory");

  // Initialised data: the linker put its initial values in flash, at __data_load.
  const uint32_t* from = __data_load;
  // cppcheck-suppress comparePointers ; the linker script sets both symbols around one region
  for (uint32_t* to = __data_start; to < __data_end;) {
    *to++ = *from++;
  }
  // Zero-initialised data.
  // cppcheck-suppress comparePointers ; the linker script sets both symbols around one region
  for (uint32_t* to = __bss_start; to < __bss_end;) {
    *to++ = 0;
  }
  // Static constructors (C++ globals such as the App), in the order the linker script collected them.
  for (const Constructor* ctor = __init_array_start; ctor < __init_array_end; ++ctor) {
    (*ctor)();
  }

  main();
  // main() never returns on a board; if it does, stop in a known place.
  Default_Handler();
}
