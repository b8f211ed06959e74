// The bxCAN register block of the STM32F407 (RM0090, chapter "Controller area network (bxCAN)"):
// layout and bit definitions, written from the reference manual. CAN1 sits at 0x40006400 (APB1);
// it owns the filter banks, which CAN1 and CAN2 share (FMR.CAN2SB is the first bank of CAN2).
//
// The block is a template over the register type so that one layout serves the MCU
// (BxCanRegisters: volatile uint32_t, each access a plain load or store) and the host tests (a fake
// whose registers behave like the hardware, tests/support/fake_bxcan.hpp). The offsets are checked
// against RM0090 below.
#pragma once

#include <cstddef>
#include <cstdint>

namespace sixdof::stm32f4 {

template <typename Reg>
struct BxCanRegisterBlock {
  struct TxMailbox {
    Reg TIR;   ///< identifier, RTR, IDE, TXRQ
    Reg TDTR;  ///< DLC (and the time stamp in time-triggered mode)
    Reg TDLR;  ///< data bytes 0..3, byte 0 in bits 7..0
    Reg TDHR;  ///< data bytes 4..7
  };
  struct RxMailbox {
    Reg RIR;   ///< identifier, RTR, IDE
    Reg RDTR;  ///< DLC, filter match index, time stamp
    Reg RDLR;  ///< data bytes 0..3
    Reg RDHR;  ///< data bytes 4..7
  };
  struct FilterBank {
    Reg FR1;
    Reg FR2;
  };

  Reg MCR;                 ///< 0x000 master control
  Reg MSR;                 ///< 0x004 master status
  Reg TSR;                 ///< 0x008 transmit status
  Reg RF0R;                ///< 0x00C receive FIFO 0
  Reg RF1R;                ///< 0x010 receive FIFO 1
  Reg IER;                 ///< 0x014 interrupt enable
  Reg ESR;                 ///< 0x018 error status
  Reg BTR;                 ///< 0x01C bit timing (writable in initialization mode only)
  uint32_t reserved0[88];  // 0x020..0x17F
  TxMailbox tx[3];         ///< 0x180, 0x190, 0x1A0
  RxMailbox rx[2];         ///< 0x1B0 (FIFO 0), 0x1C0 (FIFO 1)
  uint32_t reserved1[12];  // 0x1D0..0x1FF
  Reg FMR;                 ///< 0x200 filter master (FINIT, CAN2SB)
  Reg FM1R;                ///< 0x204 filter mode: bit n = bank n in identifier-list mode
  uint32_t reserved2;
  Reg FS1R;  ///< 0x20C filter scale: bit n = bank n single 32-bit
  uint32_t reserved3;
  Reg FFA1R;  ///< 0x214 filter FIFO assignment: bit n = bank n to FIFO 1
  uint32_t reserved4;
  Reg FA1R;               ///< 0x21C filter activation
  uint32_t reserved5[8];  // 0x220..0x23F
  FilterBank bank[28];    ///< 0x240 + 8·n
};

/// The register block as the MCU sees it.
struct BxCanRegisters : BxCanRegisterBlock<volatile uint32_t> {};

constexpr uintptr_t kCan1Base = 0x40006400u;

namespace bxcan {

// MCR
constexpr uint32_t MCR_INRQ = 1u << 0;   ///< initialization request
constexpr uint32_t MCR_SLEEP = 1u << 1;  ///< sleep request (set at reset)
constexpr uint32_t MCR_TXFP = 1u << 2;   ///< transmit priority by request order (else by identifier)
constexpr uint32_t MCR_RFLM = 1u << 3;   ///< receive FIFO locked on overrun (else the last message is overwritten)
constexpr uint32_t MCR_NART = 1u << 4;   ///< no automatic retransmission
constexpr uint32_t MCR_AWUM = 1u << 5;   ///< automatic wake-up
constexpr uint32_t MCR_ABOM = 1u << 6;   ///< automatic bus-off management
constexpr uint32_t MCR_TTCM = 1u << 7;   ///< time-triggered communication
constexpr uint32_t MCR_RESET = 1u << 15;
constexpr uint32_t MCR_DBF = 1u << 16;  ///< CAN frozen while the core is halted by a debugger (set at reset)

// MSR (ERRI, WKUI, SLAKI: write 1 to clear)
constexpr uint32_t MSR_INAK = 1u << 0;
constexpr uint32_t MSR_SLAK = 1u << 1;
constexpr uint32_t MSR_ERRI = 1u << 2;
constexpr uint32_t MSR_WKUI = 1u << 3;
constexpr uint32_t MSR_SLAKI = 1u << 4;
constexpr uint32_t MSR_TXM = 1u << 8;
constexpr uint32_t MSR_RXM = 1u << 9;
constexpr uint32_t MSR_SAMP = 1u << 10;
constexpr uint32_t MSR_RX = 1u << 11;

// TSR, per mailbox m = 0..2 (RQCPm: write 1 to clear RQCP, TXOK, ALST, TERR; ABRQm: write 1 to abort)
constexpr uint32_t TSR_RQCP(unsigned m) { return 1u << (8 * m); }
constexpr uint32_t TSR_TXOK(unsigned m) { return 2u << (8 * m); }
constexpr uint32_t TSR_ALST(unsigned m) { return 4u << (8 * m); }
constexpr uint32_t TSR_TERR(unsigned m) { return 8u << (8 * m); }
constexpr uint32_t TSR_ABRQ(unsigned m) { return 0x80u << (8 * m); }
constexpr uint32_t TSR_TME(unsigned m) { return 1u << (26 + m); }
constexpr uint32_t TSR_LOW(unsigned m) { return 1u << (29 + m); }
constexpr uint32_t TSR_RQCP_ALL = TSR_RQCP(0) | TSR_RQCP(1) | TSR_RQCP(2);
constexpr uint32_t TSR_TME_ALL = TSR_TME(0) | TSR_TME(1) | TSR_TME(2);
constexpr unsigned TSR_CODE_SHIFT = 24;
constexpr uint32_t TSR_CODE_MASK = 3u << TSR_CODE_SHIFT;

// RFxR (FULL, FOVR: write 1 to clear; RFOM: set to release the output mailbox)
constexpr uint32_t RFR_FMP_MASK = 3u;
constexpr uint32_t RFR_FULL = 1u << 3;
constexpr uint32_t RFR_FOVR = 1u << 4;
constexpr uint32_t RFR_RFOM = 1u << 5;

// IER
constexpr uint32_t IER_TMEIE = 1u << 0;
constexpr uint32_t IER_FMPIE0 = 1u << 1;
constexpr uint32_t IER_FFIE0 = 1u << 2;
constexpr uint32_t IER_FOVIE0 = 1u << 3;
constexpr uint32_t IER_FMPIE1 = 1u << 4;
constexpr uint32_t IER_FFIE1 = 1u << 5;
constexpr uint32_t IER_FOVIE1 = 1u << 6;
constexpr uint32_t IER_EWGIE = 1u << 8;
constexpr uint32_t IER_EPVIE = 1u << 9;
constexpr uint32_t IER_BOFIE = 1u << 10;
constexpr uint32_t IER_LECIE = 1u << 11;
constexpr uint32_t IER_ERRIE = 1u << 15;
constexpr uint32_t IER_WKUIE = 1u << 16;
constexpr uint32_t IER_SLKIE = 1u << 17;

// ESR
constexpr uint32_t ESR_EWGF = 1u << 0;  ///< error warning: TEC or REC ≥ 96
constexpr uint32_t ESR_EPVF = 1u << 1;  ///< error passive: TEC or REC > 127
constexpr uint32_t ESR_BOFF = 1u << 2;  ///< bus-off: TEC > 255
constexpr unsigned ESR_LEC_SHIFT = 4;
constexpr uint32_t ESR_LEC_MASK = 7u << ESR_LEC_SHIFT;
constexpr unsigned ESR_TEC_SHIFT = 16;
constexpr unsigned ESR_REC_SHIFT = 24;

// BTR: BRP = prescaler − 1, TS1/TS2/SJW = quanta − 1
constexpr unsigned BTR_BRP_SHIFT = 0;
constexpr uint32_t BTR_BRP_MASK = 0x3FFu;
constexpr unsigned BTR_TS1_SHIFT = 16;
constexpr uint32_t BTR_TS1_MASK = 0xFu << BTR_TS1_SHIFT;
constexpr unsigned BTR_TS2_SHIFT = 20;
constexpr uint32_t BTR_TS2_MASK = 0x7u << BTR_TS2_SHIFT;
constexpr unsigned BTR_SJW_SHIFT = 24;
constexpr uint32_t BTR_SJW_MASK = 0x3u << BTR_SJW_SHIFT;
constexpr uint32_t BTR_LBKM = 1u << 30;
constexpr uint32_t BTR_SILM = 1u << 31;

// TIxR / RIxR (and the 32-bit filter registers, which use the same layout; bit 0 is TXRQ in TIxR)
constexpr uint32_t IR_TXRQ = 1u << 0;
constexpr uint32_t IR_RTR = 1u << 1;
constexpr uint32_t IR_IDE = 1u << 2;
constexpr unsigned IR_EXID_SHIFT = 3;   ///< the whole 29-bit identifier when IDE
constexpr unsigned IR_STID_SHIFT = 21;  ///< the 11-bit identifier
// TDTxR / RDTxR
constexpr uint32_t DTR_DLC_MASK = 0xFu;
constexpr unsigned RDTR_FMI_SHIFT = 8;
constexpr uint32_t RDTR_FMI_MASK = 0xFFu << RDTR_FMI_SHIFT;

// 16-bit filter halves: STID[10:0] in 15..5, RTR 4, IDE 3, EXID[17:15] in 2..0
constexpr unsigned F16_STID_SHIFT = 5;
constexpr uint32_t F16_RTR = 1u << 4;
constexpr uint32_t F16_IDE = 1u << 3;

// FMR
constexpr uint32_t FMR_FINIT = 1u << 0;
constexpr unsigned FMR_CAN2SB_SHIFT = 8;
constexpr uint32_t FMR_CAN2SB_MASK = 0x3Fu << FMR_CAN2SB_SHIFT;

constexpr unsigned kFilterBanksTotal = 28;  ///< shared by CAN1 and CAN2

}  // namespace bxcan

// RM0090's offsets (a macro: static_assert needs the member as a token).
// NOLINTNEXTLINE(cppcoreguidelines-macro-usage)
#define SIXDOF_BXCAN_OFFSET(member, offset) \
  static_assert(offsetof(BxCanRegisterBlock<volatile uint32_t>, member) == (offset), "bxCAN: " #member)
SIXDOF_BXCAN_OFFSET(MCR, 0x000);
SIXDOF_BXCAN_OFFSET(MSR, 0x004);
SIXDOF_BXCAN_OFFSET(TSR, 0x008);
SIXDOF_BXCAN_OFFSET(RF0R, 0x00C);
SIXDOF_BXCAN_OFFSET(RF1R, 0x010);
SIXDOF_BXCAN_OFFSET(IER, 0x014);
SIXDOF_BXCAN_OFFSET(ESR, 0x018);
SIXDOF_BXCAN_OFFSET(BTR, 0x01C);
SIXDOF_BXCAN_OFFSET(tx[0].TIR, 0x180);
SIXDOF_BXCAN_OFFSET(tx[0].TDTR, 0x184);
SIXDOF_BXCAN_OFFSET(tx[0].TDLR, 0x188);
SIXDOF_BXCAN_OFFSET(tx[0].TDHR, 0x18C);
SIXDOF_BXCAN_OFFSET(tx[1].TIR, 0x190);
SIXDOF_BXCAN_OFFSET(tx[2].TIR, 0x1A0);
SIXDOF_BXCAN_OFFSET(tx[2].TDHR, 0x1AC);
SIXDOF_BXCAN_OFFSET(rx[0].RIR, 0x1B0);
SIXDOF_BXCAN_OFFSET(rx[0].RDTR, 0x1B4);
SIXDOF_BXCAN_OFFSET(rx[0].RDLR, 0x1B8);
SIXDOF_BXCAN_OFFSET(rx[0].RDHR, 0x1BC);
SIXDOF_BXCAN_OFFSET(rx[1].RIR, 0x1C0);
SIXDOF_BXCAN_OFFSET(rx[1].RDHR, 0x1CC);
SIXDOF_BXCAN_OFFSET(FMR, 0x200);
SIXDOF_BXCAN_OFFSET(FM1R, 0x204);
SIXDOF_BXCAN_OFFSET(FS1R, 0x20C);
SIXDOF_BXCAN_OFFSET(FFA1R, 0x214);
SIXDOF_BXCAN_OFFSET(FA1R, 0x21C);
SIXDOF_BXCAN_OFFSET(bank[0].FR1, 0x240);
SIXDOF_BXCAN_OFFSET(bank[0].FR2, 0x244);
SIXDOF_BXCAN_OFFSET(bank[1].FR1, 0x248);
SIXDOF_BXCAN_OFFSET(bank[13].FR1, 0x2A8);
SIXDOF_BXCAN_OFFSET(bank[27].FR2, 0x31C);
#undef SIXDOF_BXCAN_OFFSET
static_assert(sizeof(BxCanRegisters) == 0x320, "bxCAN: block size");

}  // namespace sixdof::stm32f4
