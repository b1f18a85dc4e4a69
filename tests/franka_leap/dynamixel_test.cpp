// The Dynamixel Protocol 2.0 driver: packets byte for byte, the parser under random input, and the
// real serial code against a simulated bus of 16 XC330s on a pseudo-terminal, with faults.
#include "../../examples/franka_leap/leap_hand_driver.hpp"
#include "virtual_dynamixel_bus.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace {

using namespace codex::dynamixel;
using codex::testing::VirtualDynamixelBus;

Bytes bytes(std::initializer_list<int> v) {
  Bytes out;
  for (int b : v) out.push_back(static_cast<std::uint8_t>(b));
  return out;
}

TEST(DynamixelProtocol, Crc16CheckValue) {
  const std::string text = "123456789";
  EXPECT_EQ(crc16(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size())),
            0xFEE8);
}

TEST(DynamixelProtocol, PingPacketMatchesTheManual) {
  EXPECT_EQ(ping_packet(1), bytes({0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01, 0x19, 0x4E}));
}

TEST(DynamixelProtocol, ReadWriteAndSyncLayouts) {
  // READ id 1, address 132, 4 bytes: params 84 00 04 00, LEN 7.
  const Bytes r = read_packet(1, 132, 4);
  EXPECT_EQ(Bytes(r.begin(), r.end() - 2),
            bytes({0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00, 0x02, 0x84, 0x00, 0x04, 0x00}));
  const Bytes w = write_packet(1, 116, bytes({0x00, 0x02, 0x00, 0x00}));
  EXPECT_EQ(w[5], 9);  // 2 address + 4 data + 3
  EXPECT_EQ(w[7], 0x03);
  const std::vector<SyncWriteItem> items = {{1, bytes({1, 2})}, {2, bytes({3, 4})}};
  const Bytes s = sync_write_packet(64, 2, items);
  EXPECT_EQ(s[4], 0xFE);
  EXPECT_EQ(Bytes(s.begin() + 7, s.end() - 2), bytes({0x83, 64, 0, 2, 0, 1, 1, 2, 2, 3, 4}));
  EXPECT_THROW(sync_write_packet(64, 3, items), std::invalid_argument);
  const Bytes sr = sync_read_packet(126, 10, bytes({0, 1, 2}));
  EXPECT_EQ(Bytes(sr.begin() + 7, sr.end() - 2), bytes({0x82, 126, 0, 10, 0, 0, 1, 2}));
  // Every packet's CRC covers header to last parameter, little-endian.
  const std::uint16_t crc = crc16(std::span(sr.data(), sr.size() - 2));
  EXPECT_EQ(sr[sr.size() - 2], crc & 0xFF);
  EXPECT_EQ(sr[sr.size() - 1], crc >> 8);
}

TEST(DynamixelProtocol, ByteStuffingCountsInTheLength) {
  // Goal position data FF FF FD 00 contains the header pattern: one FD is stuffed.
  const Bytes w = write_packet(3, 116, bytes({0xFF, 0xFF, 0xFD, 0x00}));
  EXPECT_EQ(w[5], 10);  // 9 + the stuffed byte
  EXPECT_EQ(Bytes(w.begin() + 10, w.end() - 2), bytes({0xFF, 0xFF, 0xFD, 0xFD, 0x00}));
  PacketParser parser;
  parser.feed(w);
  const auto p = parser.next();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->params, bytes({116, 0, 0xFF, 0xFF, 0xFD, 0x00}));
  // stuff/unstuff are inverse on random payloads rich in FF and FD.
  std::mt19937 gen(3);
  for (int t = 0; t < 2000; ++t) {
    Bytes payload(gen() % 20);
    for (auto& b : payload) b = std::array<std::uint8_t, 4>{0xFF, 0xFD, 0x00, 0x55}[gen() % 4];
    EXPECT_EQ(unstuff(stuff(payload)), payload);
  }
}

TEST(DynamixelProtocol, StatusErrorsAreDecoded) {
  EXPECT_EQ(StatusError{0x03}.describe(), "CRC error");
  EXPECT_TRUE(StatusError{0x80}.hardware_alert());
  EXPECT_EQ(StatusError{0x80}.describe(), "hardware alert");
  EXPECT_EQ(StatusError{0x84}.describe(), "data range error, hardware alert");
  EXPECT_EQ(describe_hardware_error(0x24), "overheating, overload");
}

TEST(DynamixelProtocol, ParserResynchronisesAndRejectsBadCrc) {
  PacketParser parser;
  Bytes stream = bytes({0x00, 0xFF, 0x12, 0xFF, 0xFF});  // garbage, including a partial header
  const Bytes good = status_packet(5, 0, bytes({1, 2, 3}));
  Bytes bad = status_packet(6, 0, bytes({4}));
  bad.back() ^= 1;
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), good.begin(), good.end());
  // Byte by byte, as a slow line delivers it.
  std::vector<Packet> got;
  for (std::uint8_t b : stream) {
    parser.feed(std::span(&b, 1));
    while (auto p = parser.next()) got.push_back(*p);
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 5);
  EXPECT_TRUE(got[0].is_status());
  EXPECT_EQ(got[0].params, bytes({0, 1, 2, 3}));
  EXPECT_EQ(parser.bad_crc_count(), 1u);
  EXPECT_EQ(parser.last_bad_crc_id(), 6);
}

// Fuzz-style: random bytes, random chunking, real packets mixed in. The parser must never crash,
// never return a packet that was not sent, and find every intact packet that was.
TEST(DynamixelProtocol, ParserSurvivesRandomBytes) {
  std::mt19937_64 gen(11);
  for (int round = 0; round < 300; ++round) {
    PacketParser parser;
    Bytes stream;
    std::vector<Bytes> sent;
    for (int k = 0; k < 20; ++k) {
      if (gen() % 3 == 0) {
        Bytes params(gen() % 12);
        for (auto& b : params) b = static_cast<std::uint8_t>(gen() % 4 == 0 ? 0xFF : gen());
        sent.push_back(params);
        const Bytes p = status_packet(static_cast<std::uint8_t>(gen() % 16), 0, params);
        stream.insert(stream.end(), p.begin(), p.end());
      } else {
        const std::size_t n = gen() % 30;
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint64_t r = gen();
          stream.push_back(r % 5 == 0   ? 0xFF
                           : r % 5 == 1 ? 0xFD
                                        : static_cast<std::uint8_t>(r >> 8));
        }
      }
    }
    std::size_t at = 0, found = 0;
    while (at < stream.size()) {
      const std::size_t n = std::min<std::size_t>(stream.size() - at, 1 + gen() % 17);
      parser.feed(std::span(stream.data() + at, n));
      at += n;
      while (auto p = parser.next()) {
        // Only what was on the wire with a valid CRC comes out: the packet, encoded again
        // (header, stuffing, CRC), is a run of bytes of the stream.
        const Bytes again = make_packet(p->id, p->instruction, p->params);
        ASSERT_NE(std::search(stream.begin(), stream.end(), again.begin(), again.end()),
                  stream.end());
        if (p->is_status() && !p->params.empty() && p->params[0] == 0) {
          const Bytes params(p->params.begin() + 1, p->params.end());
          if (std::find(sent.begin(), sent.end(), params) != sent.end()) ++found;
        }
      }
    }
    // Garbage just before a packet can make a fake header swallow it, so not all are guaranteed;
    // most must come through.
    EXPECT_GE(found * 10, sent.size() * 6) << "round " << round;
    EXPECT_LE(parser.buffered(), PacketParser::kMaxLength + 8);
  }
}

struct BusFixture {
  VirtualDynamixelBus virtual_bus;
  SerialPort port{virtual_bus.device(), 4000000};
  DynamixelBus bus{port, BusOptions{std::chrono::microseconds(30000)}};
};

TEST(DynamixelBus, PingReadWriteThroughTheRealSerialPort) {
  BusFixture f;
  EXPECT_EQ(f.bus.ping(3), VirtualDynamixelBus::kModelNumber);
  f.bus.write_value(3, Xc330::kGoalCurrent, 350, 2);
  EXPECT_EQ(f.virtual_bus.value(3, Xc330::kGoalCurrent, 2), 350u);
  const Bytes id = f.bus.read(3, 7, 1);
  EXPECT_EQ(id, bytes({3}));
  // The bytes on the wire are the packets, byte for byte.
  EXPECT_EQ(f.virtual_bus.received().front(), ping_packet(3));
}

TEST(DynamixelBus, SyncWriteThenSyncReadOfAllSixteen) {
  BusFixture f;
  std::vector<SyncWriteItem> items;
  std::vector<std::uint8_t> ids;
  for (int id = 0; id < 16; ++id) {
    f.virtual_bus.set_value(id, Xc330::kTorqueEnable, 1, 1);
    SyncWriteItem item;
    item.id = static_cast<std::uint8_t>(id);
    append_le(item.data, 2000 + 10 * id, 4);
    items.push_back(item);
    ids.push_back(static_cast<std::uint8_t>(id));
  }
  f.bus.sync_write(Xc330::kGoalPosition, 4, items);
  const auto data = f.bus.sync_read(Xc330::kPresentPosition, 4, ids);
  ASSERT_EQ(data.size(), 16u);
  for (int id = 0; id < 16; ++id) EXPECT_EQ(read_le(data[id], 0, 4), 2000u + 10 * id);
}

template <typename F>
void expect_servo_error(F&& f, int servo, const std::string& words) {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    f();
    FAIL() << "no error";
  } catch (const DynamixelError& e) {
    EXPECT_EQ(e.servo_id(), servo) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("servo " + std::to_string(servo)), std::string::npos);
  }
  // Nothing hangs: every failure returns within a generous multiple of the timeouts.
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
}

TEST(DynamixelBus, FaultsAreReportedWithTheServoId) {
  BusFixture f;
  f.virtual_bus.remove_servo(7);
  expect_servo_error([&] { f.bus.ping(7); }, 7, "no reply");
  const std::vector<std::uint8_t> ids = {5, 6, 7, 8};
  expect_servo_error([&] { f.bus.sync_read(132, 4, ids); }, 7, "no reply");

  f.virtual_bus.corrupt_crc_of(9);
  expect_servo_error([&] { f.bus.read(9, 132, 4); }, 9, "CRC");
  const std::vector<std::uint8_t> with9 = {8, 9, 10};
  expect_servo_error([&] { f.bus.sync_read(132, 4, with9); }, 9, "CRC");

  f.virtual_bus.truncate_replies_of(11);
  expect_servo_error([&] { f.bus.ping(11); }, 11, "partial packet");

  expect_servo_error([&] { f.bus.read(2, 140, 20); }, 2, "data range error");  // past the table

  f.virtual_bus.stall(true);
  expect_servo_error([&] { f.bus.ping(0); }, 0, "no reply");
  f.virtual_bus.stall(false);
  EXPECT_EQ(f.bus.ping(0), VirtualDynamixelBus::kModelNumber);  // the bus recovers
}

TEST(LeapHandDriver, StartUpSequenceConfiguresEveryServo) {
  BusFixture f;
  LeapHandDriver hand(f.bus);
  hand.start();
  for (int id = 0; id < 16; ++id) {
    EXPECT_EQ(f.virtual_bus.value(id, Xc330::kOperatingMode, 1), 5u) << id;
    EXPECT_EQ(f.virtual_bus.value(id, Xc330::kTorqueEnable, 1), 1u);
    EXPECT_EQ(f.virtual_bus.value(id, Xc330::kGoalCurrent, 2), 350u);
    const bool abduction = id == 0 || id == 4 || id == 8;
    EXPECT_EQ(f.virtual_bus.value(id, Xc330::kPositionP, 2), abduction ? 450u : 600u);
    EXPECT_EQ(f.virtual_bus.value(id, Xc330::kPositionD, 2), abduction ? 150u : 200u);
  }
  // 2048 ticks is the flat hand: simulation angle 0.
  EXPECT_NEAR(hand.read().position_rad.cwiseAbs().maxCoeff(), 0.0, 1e-9);
}

TEST(LeapHandDriver, TargetsAreClippedRateLimitedAndConverted) {
  BusFixture f;
  LeapHandDriver hand(f.bus);
  hand.start();
  Eigen::VectorXd q = Eigen::VectorXd::Constant(16, 0.5);
  q(1) = 10.0;  // far past the MCP limit 2.23
  // One 10 ms step moves at most max_speed * dt = 0.04 rad.
  const Eigen::VectorXd sent = hand.command(q, 0.01);
  EXPECT_NEAR(sent(0), 0.04, 1e-12);
  for (int k = 0; k < 200; ++k) hand.command(q, 0.01);
  const auto state = hand.read();
  EXPECT_NEAR(state.position_rad(0), 0.5, 2e-3);   // 1 tick = 1.5 mrad
  EXPECT_NEAR(state.position_rad(1), 2.23, 2e-3);  // clipped to the limit
  EXPECT_EQ(f.virtual_bus.value(0, Xc330::kGoalPosition, 4),
            static_cast<std::uint32_t>(sim_angle_to_ticks(0.5)));  // motor = sim + pi
  EXPECT_EQ(sim_angle_to_ticks(0.0), 2048);
  EXPECT_NEAR(ticks_to_sim_angle(3072), std::numbers::pi / 2, 1e-12);
  EXPECT_THROW(hand.command(Eigen::VectorXd::Zero(15), 0.01), codex::Error);
}

TEST(LeapHandDriver, JointOrderMapsToMotorIds) {
  BusFixture f;
  LeapHandDriverOptions o;
  std::reverse(o.motor_ids.begin(), o.motor_ids.end());  // joint k on motor 15 - k
  LeapHandDriver hand(f.bus, o);
  hand.start();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(16);
  q(2) = 0.3;
  for (int k = 0; k < 50; ++k) hand.command(q, 0.01);
  // SYNC_WRITE has no reply, so the virtual servos may still be working through the last writes
  // when command() returns; the read's round trip comes after them on the bus.
  const double position = hand.read().position_rad(2);
  EXPECT_EQ(f.virtual_bus.value(13, Xc330::kGoalPosition, 4),
            static_cast<std::uint32_t>(sim_angle_to_ticks(0.3)));
  EXPECT_NEAR(position, 0.3, 2e-3);
}

TEST(LeapHandDriver, MissingServosAndALostBusStopTheHand) {
  {
    BusFixture f;
    f.virtual_bus.remove_servo(12);
    f.virtual_bus.remove_servo(14);
    LeapHandDriver hand(f.bus);
    expect_servo_error([&] { hand.start(); }, 12, "missing servos: 12, 14");
    EXPECT_FALSE(hand.started());
  }
  BusFixture f;
  LeapHandDriver hand(f.bus);
  hand.start();
  f.virtual_bus.remove_servo(4);  // unplugged mid-run
  expect_servo_error([&] { hand.read(); }, 4, "no reply");
  EXPECT_FALSE(hand.started());
  for (int id : {0, 3, 5, 15})  // torque is off on every servo that still listens
    EXPECT_EQ(f.virtual_bus.value(id, Xc330::kTorqueEnable, 1), 0u) << id;
}

TEST(SerialPort, RefusesUnknownBaudAndMissingDevices) {
  EXPECT_THROW(SerialPort("/dev/null", 12345), SerialError);
  EXPECT_THROW(SerialPort("/nonexistent/ttyUSB0", 1000000), SerialError);
  EXPECT_THROW(SerialPort("/dev/null", 1000000), SerialError);  // not a terminal
}

}  // namespace
