// A protocol message as the CAN frame it encodes to, checked to encode (tests of the App and its peers).
#pragma once

#include "firmware/protocol/protocol.hpp"

#include <CppUTest/TestHarness.h>

namespace sixdof::test {

template <class M>
hal::CanFrame frame_of(const M& m) {
  hal::CanFrame f;
  CHECK_TRUE(protocol::encode(m, &f) == protocol::Result::Ok);
  return f;
}

}  // namespace sixdof::test
