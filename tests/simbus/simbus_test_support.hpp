// Helpers shared by the simulated-bus tests: build instruction packets with the project's codec and
// collect what the bus puts on the wire.
#ifndef GAIT_TESTS_SIMBUS_TEST_SUPPORT_HPP
#define GAIT_TESTS_SIMBUS_TEST_SUPPORT_HPP

#include <cstdint>
#include <vector>

#include "gait/dxl.h"
#include "gait/simbus/bus.hpp"

namespace gait::simbus::test {

using Bytes = std::vector<std::uint8_t>;

inline Bytes instruction(std::uint8_t id, std::uint8_t inst, const Bytes& params = {}) {
  Bytes out(DXL_PACKET_BYTES_MAX);
  out.resize(dxl_encode(out.data(), out.size(), id, inst, params.data(), params.size()));
  return out;
}

inline Bytes write_byte(std::uint8_t id, std::uint8_t address, std::uint8_t value) {
  return instruction(id, DXL_INST_WRITE, {address, value});
}

inline Bytes write_word(std::uint8_t id, std::uint8_t address, std::uint16_t value) {
  return instruction(id, DXL_INST_WRITE, {address, dxl_lo(value), dxl_hi(value)});
}

inline Bytes read(std::uint8_t id, std::uint8_t address, std::uint8_t length) {
  return instruction(id, DXL_INST_READ, {address, length});
}

// The status bytes the servos answer to packet, end to end as on the wire.
inline Bytes round_trip(Bus& bus, const Bytes& packet) { return Bus::wire_bytes(bus.feed(packet)); }

// A status packet with no parameters, for the common "which error bits?" comparisons.
inline Bytes status(std::uint8_t id, std::uint8_t error_bits, const Bytes& params = {}) {
  return instruction(id, error_bits, params);  // same framing: the fifth byte is the error byte
}

}  // namespace gait::simbus::test

#endif
