#!/usr/bin/env bash
# The system label again, on the host-asan build: sixdof-host, -drivesim and -ctl under AddressSanitizer
# and UBSan on vcan0 (tools/sixdof test runs it after the host build's system label).
# ASan reserves its shadow memory at a fixed range of 16 TiB, which a process of User-Mode Linux (an
# address space of 512 GiB) cannot hold: every program aborts at start ("Shadow memory range
# interleaves with an existing memory mapping"). So this run takes the running kernel when it has vcan
# and otherwise the QEMU way of with_vcan.sh (a real x86-64 kernel; TCG without /dev/kvm), never UML.
# SIXDOF_VCAN set by the caller is kept.
#   tests/system/asan_system.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
way=${SIXDOF_VCAN:-auto}
if [ "$way" = auto ]; then
  if SIXDOF_VCAN=kernel tests/system/with_vcan.sh true > /dev/null 2>&1; then way=kernel; else way=qemu; fi
fi
SIXDOF_VCAN=$way exec tests/system/with_vcan.sh ctest --preset host-asan -L system --output-on-failure
