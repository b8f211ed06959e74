// The STM32F407 image: the firmware App on CAN1 (bxCAN, PD0 RX / PD1 TX) at 168 MHz.
//
// main() brings the board up in this order: the clock tree (HSE, else HSI, through the PLL), the
// reset cause and the fault record of the previous run (reported as text on the ITM log, then
// cleared), TIM2 as the 1 MHz clock, the CAN pins and the bxCAN driver, the App (which validates its
// image and arms the watchdog in start()), the interrupts, and the control tick. Then, for ever, in
// thread mode: wait for the tick (WFI), App::poll + App::tick, count an overrun when the next tick came
// during the cycle, empty the log between cycles. No heap: every object here is static storage.
#include <cstddef>
#include <cstdint>

#include "firmware/app.hpp"
#include "firmware/config_block.hpp"
#include "firmware/firmware_config.hpp"
#include "firmware/generated/firmware_config.hpp"
#include "firmware/generated/gain_table.hpp"
#include "firmware/generated/mpr_table.hpp"
#include "platform/gain_table.hpp"
#include "platform/little_endian.hpp"
#include "ports/stm32f4/board_status.hpp"
#include "ports/stm32f4/bxcan.hpp"
#include "ports/stm32f4/bxcan_registers.hpp"
#include "ports/stm32f4/bxcan_timing.hpp"
#include "ports/stm32f4/clock_tree.hpp"
#include "ports/stm32f4/fault_record.hpp"
#include "ports/stm32f4/gpio.hpp"
#include "ports/stm32f4/itm_log.hpp"
#include "ports/stm32f4/iwdg_watchdog.hpp"
#include "ports/stm32f4/registers.hpp"
#include "ports/stm32f4/tick_timer.hpp"
#include "ports/stm32f4/timer_clock.hpp"

namespace sixdof::stm32f4 {

BoardStatus board_status;  // external linkage: a debugger reads it by name

}  // namespace sixdof::stm32f4

namespace {

using namespace sixdof::stm32f4;

// --- CAN bit timing, fixed at compile time -------------------------------------------------------------
// The configuration (the block in sector 10) must have this bit rate, which main() checks before it
// starts the controller.
constexpr uint32_t kCanBitrate = 1000000;
constexpr BitTiming kCanTiming = can_bit_timing(kApb1Hz, kCanBitrate);
static_assert(kCanTiming.prescaler != 0, "no exact bxCAN timing for the bit rate at APB1");
static_assert(bit_rate(kCanTiming, kApb1Hz) == 1000000, "exactly 1 Mbit/s from the 42 MHz APB1");
static_assert(sample_point_permille(kCanTiming) >= 850 && sample_point_permille(kCanTiming) <= 875,
              "sample point 85.0..87.5 % (CiA 301 recommends 87.5 %; 85.7 % is the nearest at 1 Mbit/s)");

// --- The configuration block and the gain table, each in a flash sector of its own --------------------
// The defaults (the configuration and the table the image was built with, as blocks) are linked into
// .config_block and .gain_table, which stm32f4.ld puts at 0x080C0000 (sector 10) and 0x080E0000
// (sector 11). The board reads both from those addresses, so a block or a table written there later
// (st-flash write config_block.bin 0x080C0000, gain_table.bin 0x080E0000) replaces it without a rebuild.
// Nothing else of the configuration is compiled in.
template <size_t N>
struct FlashBytes {
  uint8_t bytes[N];
};
template <size_t N>
constexpr FlashBytes<N> flash_bytes(const uint8_t (&blob)[N]) {
  FlashBytes<N> f{};
  for (size_t i = 0; i < N; ++i) f.bytes[i] = blob[i];
  return f;
}
__attribute__((section(".config_block"), used)) const auto default_config_block =
    flash_bytes(sixdof::generated::kConfigBlockBlob);
__attribute__((section(".gain_table"), used)) const auto default_gain_table =
    flash_bytes(sixdof::generated::kGainTableBlob);

}  // namespace

// From the linker script: each sector's start and size. Read through these, never through the defaults
// above, whose contents the compiler knows and might fold into the code.
extern "C" const uint8_t __config_block_start[];
extern "C" const uint8_t __config_block_capacity[];  // an absolute symbol: its address is the size
extern "C" const uint8_t __gain_table_start[];
extern "C" const uint8_t __gain_table_capacity[];

namespace {

/// Where each header keeps its payload size (firmware/config_block.hpp, platform/gain_table.hpp).
constexpr size_t kConfigSizeAt = 8, kGainTableSizeAt = 16;

/// A blob's length from its own header (header_bytes + the u32 payload size at size_offset), bounded by
/// its sector: erased flash (0xFF…) or a header claiming more than fits gives the whole sector, which
/// the parser then refuses (the gain table: BadSize; the configuration block: BadMagic or BadSize).
size_t flashed_bytes(const uint8_t* start, const uint8_t* capacity_symbol, size_t header_bytes, size_t size_offset) {
  const size_t capacity = reinterpret_cast<uintptr_t>(capacity_symbol);
  const uint32_t payload = sixdof::get_u32(start + size_offset);
  if (payload > capacity - header_bytes) return capacity;
  return header_bytes + payload;
}

/// The image from flash. A configuration block that parse_config_block refuses leaves image.config at
/// FirmwareConfig{} (no platform's: the App does not run it) and the reason in image.config_block,
/// which makes the App latch ConfigInvalid; main() logs the reason.
sixdof::AppImage board_image() {
  sixdof::AppImage image;
  image.config_block = sixdof::parse_config_block(
      __config_block_start,
      flashed_bytes(__config_block_start, __config_block_capacity, sixdof::kConfigBlockHeaderBytes, kConfigSizeAt),
      &image.config);
  image.gain_table = __gain_table_start;
  image.gain_table_bytes =
      flashed_bytes(__gain_table_start, __gain_table_capacity, sixdof::kGainHeaderBytes, kGainTableSizeAt);
  image.mpr = sixdof::generated::kMprTable;
  return image;
}

// --- The Discovery board's LEDs (PD12..PD15); on another board, other pins or none ------------------------
constexpr uint32_t kLedGreen = 12;   // blinks at 1 Hz while the control loop runs
constexpr uint32_t kLedOrange = 13;  // on: the clock runs from the HSI (the crystal failed)
constexpr uint32_t kLedRed = 14;     // on: the supervisor is in Fault; blinking fast: the board halted
constexpr uint32_t kLedBlue = 15;    // on: the previous run ended in a fault record or a watchdog reset

// --- Interrupt priorities (0 most urgent; 16 levels) --------------------------------------------------
// A receive FIFO has three slots, 135 µs of frames at 1 Mbit/s: both (RX0, RX1) are served first, at one
// level, so neither preempts the other. Transmit and errors next; the tick last (it only counts, and a
// late tick is still counted, not lost).
constexpr uint8_t kPriorityCanRx = 1, kPriorityCanTx = 2, kPriorityCanError = 2, kPriorityTick = 3;

// Static storage; the App and the driver are constructed in main(), after the clock tree (function-local
// statics, no guard lock: -fno-threadsafe-statics).
TimerClock timer_clock;
TickTimer tick_timer;
IwdgWatchdog watchdog;
ItmLog itm_log;
BxCan* can1 = nullptr;  // for the interrupt handlers, set before they are enabled

TextLine& board_line(TextLine& line, uint64_t now_us) { return line.add_time(now_us).add("board: "); }

const char* reset_cause(uint32_t csr) {
  // Several flags can be set at once (a power-on sets POR and PIN); the most telling one.
  if (csr & rcc::kCsrLpwrRst) return "low_power_reset";
  if (csr & rcc::kCsrWwdgRst) return "window_watchdog_reset";
  if (csr & rcc::kCsrIwdgRst) return "watchdog_reset";
  if (csr & rcc::kCsrSftRst) return "software_reset";
  if (csr & rcc::kCsrPorRst) return "power_on";
  if (csr & rcc::kCsrBorRst) return "brown_out";
  if (csr & rcc::kCsrPinRst) return "reset_pin";
  return "unknown";
}

void report_boot(const ClockTreeResult& clocks, uint32_t csr) {
  TextLine line;
  board_line(line, 0).add("reset -> boot (").add(reset_cause(csr)).add(") clock=").add(to_string(clocks.source));
  line.add(" rcc_csr=").add_hex(csr);
  itm_log.write_line(line);
}

void report_fault(const FaultRecord& r) {
  TextLine a, b, c;
  board_line(a, 0).add("previous run ended in ").add(to_string(r.kind)).add(" (exception ").add_dec(r.exception);
  a.add(") pc=").add_hex(r.pc).add(" lr=").add_hex(r.lr).add(" xpsr=").add_hex(r.xpsr);
  board_line(b, 0).add("  cfsr=").add_hex(r.cfsr).add(" hfsr=").add_hex(r.hfsr).add(" mmfar=").add_hex(r.mmfar);
  b.add(" bfar=").add_hex(r.bfar).add(" exc_return=").add_hex(r.exc_return).add(" sp=").add_hex(r.frame_sp);
  board_line(c, 0).add("  r0=").add_hex(r.r0).add(" r1=").add_hex(r.r1).add(" r2=").add_hex(r.r2);
  c.add(" r3=").add_hex(r.r3).add(" r12=").add_hex(r.r12);
  itm_log.write_line(a);
  itm_log.write_line(b);
  itm_log.write_line(c);
}

/// The board cannot run the App (no 168 MHz, or a bit rate this image has no timing for): the CAN
/// controller is never started, so nothing goes on the bus; the red LED blinks fast, the log says why.
[[noreturn]] void halt(const char* why) {
  TextLine line;
  board_line(line, timer_clock.now_us()).add("boot -> halted (").add(why).add(")");
  itm_log.write_line(line);
  GpioRegisters& leds = gpio_regs('D');
  for (uint32_t n = 0;; ++n) {
    itm_log.drain([] { return true; });
    if ((n & 0xFFFFFu) == 0) write_pin(leds, kLedRed, (n >> 20) & 1u);
  }
}

void configure_pins() {
  rcc_regs().ahb1enr |= rcc::kAhb1GpioD;
  (void)rcc_regs().ahb1enr;
  GpioRegisters& d = gpio_regs('D');
  for (uint32_t pin : {kLedGreen, kLedOrange, kLedRed, kLedBlue}) configure_output(d, pin);
  // CAN1 on PD0 (RX) / PD1 (TX), alternate function 9. RX pulled up: without a transceiver the line
  // idles recessive, so the controller still completes its initialisation (11 recessive bits).
  configure_alternate(d, 0, 9, Pull::Up);
  configure_alternate(d, 1, 9, Pull::None);
}

/// Log a change of the tick's state, with hysteresis: "overrun" at the first tick that came while a
/// cycle ran, "on_time" again after a second of cycles without one.
void follow_overruns(uint64_t now_us) {
  constexpr uint32_t kQuietCycles = 250;
  static uint32_t seen = 0, quiet = 0;
  static bool overrunning = false;
  const uint32_t total = tick_timer.overruns();
  const bool fresh = total != seen;
  seen = total;
  if (fresh) {
    quiet = 0;
    if (overrunning) return;
    overrunning = true;
  } else {
    if (!overrunning || ++quiet < kQuietCycles) return;
    overrunning = false;
  }
  TextLine line;
  board_line(line, now_us).add(overrunning ? "tick on_time -> overrun" : "tick overrun -> on_time");
  line.add(" (overruns=").add_dec(total).add(" skipped=").add_dec(tick_timer.skipped()).add(")");
  itm_log.write_line(line);
}

}  // namespace

// --- Interrupt handlers (names from startup.c's vector table) ---------------------------------------------
extern "C" {
void TIM2_IRQHandler(void) { tick_timer.on_interrupt(); }
void CAN1_TX_IRQHandler(void) { can1->on_tx_interrupt(); }
void CAN1_RX0_IRQHandler(void) { can1->on_rx0_interrupt(); }
void CAN1_RX1_IRQHandler(void) { can1->on_rx1_interrupt(); }
void CAN1_SCE_IRQHandler(void) { can1->on_error_interrupt(); }
}

int main() {
  const ClockTreeResult clocks = configure_clock_tree();
  const uint32_t csr = rcc_regs().csr;
  rcc_regs().csr |= rcc::kCsrRmvf;  // the reset flags are sticky: cleared, so the next boot sees its own
  FaultRecord record{};
  const bool had_fault = take_fault_record(&record);

  BoardStatus& status = board_status;
  status.clock_source = clocks.source;
  status.reset_flags = csr;
  status.had_fault = had_fault;
  if (had_fault) status.last_fault = record;

  configure_pins();
  GpioRegisters& leds = gpio_regs('D');
  write_pin(leds, kLedOrange, clocks.source != ClockSource::Hse);
  write_pin(leds, kLedBlue, had_fault || (csr & rcc::kCsrIwdgRst) != 0);
  timer_clock.start();

  report_boot(clocks, csr);
  if (had_fault) report_fault(record);
  if (!clocks.ok()) halt("no_pll_clock");

  static const sixdof::AppImage image = board_image();
  if (image.config_block != sixdof::ConfigBlockError::None) {
    // The App latches Fault (boot=config_invalid) and never starts a drive; the bus still carries its
    // Status (fault config_invalid) at the placeholder's 4 ms, so the supervising computer sees why.
    TextLine line;
    board_line(line, timer_clock.now_us()).add("config_block -> refused (").add(to_string(image.config_block));
    line.add(") at ").add_hex(uint32_t(reinterpret_cast<uintptr_t>(__config_block_start)));
    itm_log.write_line(line);
  } else if (image.config.bitrate != kCanBitrate) {
    halt("can_bitrate_not_1000000");
  }

  rcc_regs().apb1enr |= rcc::kApb1Can1;
  (void)rcc_regs().apb1enr;
  static BxCan can(*reinterpret_cast<BxCanRegisters*>(kCan1Base), kCanTiming, &timer_clock);
  can1 = &can;
  status.can_start = can.start();
  if (status.can_start != sixdof::hal::CanResult::Ok) {
    TextLine line;
    board_line(line, timer_clock.now_us()).add("can1 -> not_started (").add(to_string(status.can_start)).add(")");
    itm_log.write_line(line);
  }
  nvic_enable(Irq::Can1Rx0, kPriorityCanRx);
  nvic_enable(Irq::Can1Rx1, kPriorityCanRx);  // FIFO 1: the priority filters' (the E-stop)
  nvic_enable(Irq::Can1Tx, kPriorityCanTx);
  nvic_enable(Irq::Can1Sce, kPriorityCanError);

  static sixdof::App app(can, image, &timer_clock, &watchdog, &itm_log);
  app.start(timer_clock.now_us());  // validates the image (a corrupt gain table: Fault), arms the watchdog
  status.watchdog_timeout_ms = watchdog.timeout_ms();

  const uint32_t period = sixdof::period_us(image.config);
  if (period == 0) halt("control_period_zero");  // the App has refused the configuration too
  // WFI stops the core's clock, and with it a debugger's connection and the SWO output, unless told not to.
  dbgmcu_regs().cr |= dbgmcu::kCrDbgSleep;
  tick_timer.start(period);
  nvic_enable(Irq::Tim2, kPriorityTick);

  const uint32_t blink_cycles = period < 500000u ? 500000u / period : 1u;  // a toggle every 0.5 s
  for (uint32_t cycle = 0;; ++cycle) {
    while (tick_timer.pending() == 0) {
      const bool emptied = itm_log.drain([] { return tick_timer.pending() == 0; });
      if (emptied || !ItmLog::enabled()) tick_timer.sleep_unless_pending();
    }
    tick_timer.begin_cycle();
    const uint64_t now = timer_clock.now_us();
    app.poll(now);
    app.tick(now);
    tick_timer.end_cycle();

    follow_overruns(now);
    status.cycles = cycle + 1;
    status.tick_overruns = tick_timer.overruns();
    status.ticks_skipped = tick_timer.skipped();
    status.log_dropped_lines = itm_log.dropped_lines();
    write_pin(leds, kLedGreen, (cycle / blink_cycles) & 1u);
    write_pin(leds, kLedRed, app.supervisor().state() == sixdof::SupervisorState::Fault);
  }
}
