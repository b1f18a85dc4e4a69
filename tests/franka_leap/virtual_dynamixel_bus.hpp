// Test double: a simulated Dynamixel bus of 16 virtual XC330 servos (ids 0..15, a control table of
// 147 bytes each) on the master side of a pseudo-terminal pair. The driver under test opens the
// slave side with the real SerialPort, so every byte goes through termios like on a U2D2.
//
// The servos answer PING, READ, WRITE (not broadcast), SYNC_READ (in id order) and accept
// SYNC_WRITE. Goal Position written with torque on becomes Present Position at once. Faults:
// missing servos, a servo whose replies carry a bad CRC, a servo whose replies stop half-way, and a
// stalled line (nothing answers at all).
#pragma once

#include "../../examples/franka_leap/dynamixel_protocol.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

namespace codex::testing {

class VirtualDynamixelBus {
 public:
  static constexpr std::uint16_t kModelNumber = 0x04B0;  // what these virtual servos report
  static constexpr std::size_t kTableSize = 147;

  VirtualDynamixelBus() {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0)
      throw std::runtime_error("cannot open a pseudo-terminal");
    slave_path_ = ptsname(master_);
    // Keep one slave descriptor open so the master never sees a hang-up between driver sessions.
    keep_slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY);
    termios tio{};
    if (keep_slave_ < 0 || tcgetattr(keep_slave_, &tio) != 0)
      throw std::runtime_error("cannot open the pseudo-terminal's slave side");
    cfmakeraw(&tio);  // no echo, no line editing, before the driver opens it
    tcsetattr(keep_slave_, TCSANOW, &tio);
    for (int id = 0; id < 16; ++id) {
      auto& t = tables_[id];
      t.fill(0);
      t[0] = kModelNumber & 0xFF;
      t[1] = kModelNumber >> 8;
      t[7] = static_cast<std::uint8_t>(id);
      t[11] = 3;             // position mode out of the box
      set32(id, 132, 2048);  // a flat hand
    }
    thread_ = std::thread([this] { serve(); });
  }
  ~VirtualDynamixelBus() {
    running_ = false;
    thread_.join();
    ::close(keep_slave_);
    ::close(master_);
  }

  const std::string& device() const { return slave_path_; }

  // Faults.
  void remove_servo(int id) {
    std::lock_guard l(m_);
    missing_.insert(id);
  }
  void corrupt_crc_of(int id) {
    std::lock_guard l(m_);
    bad_crc_.insert(id);
  }
  void truncate_replies_of(int id) {
    std::lock_guard l(m_);
    truncated_.insert(id);
  }
  void stall(bool on) { stalled_ = on; }

  // Inspection.
  std::uint32_t value(int id, std::uint16_t address, int bytes) const {
    std::lock_guard l(m_);
    return dynamixel::read_le(std::span(tables_[id]), address, bytes);
  }
  void set_value(int id, std::uint16_t address, std::uint32_t v, int bytes) {
    std::lock_guard l(m_);
    for (int k = 0; k < bytes; ++k) tables_[id][address + k] = (v >> (8 * k)) & 0xFF;
  }
  std::vector<dynamixel::Bytes> received() const {
    std::lock_guard l(m_);
    return received_;
  }

 private:
  void set32(int id, std::uint16_t a, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) tables_[id][a + k] = (v >> (8 * k)) & 0xFF;
  }

  void reply(int id, std::uint8_t error, const dynamixel::Bytes& params) {
    dynamixel::Bytes p = dynamixel::status_packet(static_cast<std::uint8_t>(id), error, params);
    if (bad_crc_.count(id)) p.back() ^= 0x5A;
    if (truncated_.count(id)) p.resize(p.size() / 2);
    [[maybe_unused]] const ssize_t n = ::write(master_, p.data(), p.size());
  }

  void handle(const dynamixel::Packet& in, const dynamixel::Bytes& raw) {
    using dynamixel::Instruction;
    std::lock_guard l(m_);
    received_.push_back(raw);
    const auto inst = static_cast<Instruction>(in.instruction);
    const auto& q = in.params;
    const auto present = [&](int id) { return id >= 0 && id < 16 && !missing_.count(id); };
    switch (inst) {
      case Instruction::kPing:
        if (present(in.id)) reply(in.id, 0, {kModelNumber & 0xFF, kModelNumber >> 8, 52});
        break;
      case Instruction::kRead: {
        if (!present(in.id) || q.size() != 4) break;
        const auto a = dynamixel::read_le(q, 0, 2), n = dynamixel::read_le(q, 2, 2);
        if (a + n > kTableSize) {
          reply(in.id, 4, {});  // data range error
          break;
        }
        reply(in.id, 0,
              dynamixel::Bytes(tables_[in.id].begin() + a, tables_[in.id].begin() + a + n));
        break;
      }
      case Instruction::kWrite: {
        if (q.size() < 3) break;
        const auto a = dynamixel::read_le(q, 0, 2);
        const std::size_t n = q.size() - 2;
        const auto apply = [&](int id) {
          std::copy(q.begin() + 2, q.end(), tables_[id].begin() + a);
          if (a == 116 && tables_[id][64])
            std::copy_n(tables_[id].begin() + 116, 4, tables_[id].begin() + 132);
        };
        if (a + n > kTableSize) {
          if (present(in.id)) reply(in.id, 4, {});
          break;
        }
        if (in.id == dynamixel::kBroadcastId) {
          for (int id = 0; id < 16; ++id)
            if (present(id)) apply(id);
        } else if (present(in.id)) {
          apply(in.id);
          reply(in.id, 0, {});
        }
        break;
      }
      case Instruction::kSyncWrite: {
        const auto a = dynamixel::read_le(q, 0, 2), n = dynamixel::read_le(q, 2, 2);
        for (std::size_t i = 4; i + 1 + n <= q.size(); i += 1 + n) {
          const int id = q[i];
          if (!present(id)) continue;
          std::copy_n(q.begin() + static_cast<long>(i) + 1, n, tables_[id].begin() + a);
          if (a == 116 && tables_[id][64])
            std::copy_n(tables_[id].begin() + 116, 4, tables_[id].begin() + 132);
        }
        break;
      }
      case Instruction::kSyncRead: {
        const auto a = dynamixel::read_le(q, 0, 2), n = dynamixel::read_le(q, 2, 2);
        for (std::size_t i = 4; i < q.size(); ++i) {
          const int id = q[i];
          if (!present(id)) continue;
          reply(id, 0, dynamixel::Bytes(tables_[id].begin() + a, tables_[id].begin() + a + n));
        }
        break;
      }
      default:
        if (present(in.id)) reply(in.id, 2, {});  // instruction error
    }
  }

  void serve() {
    dynamixel::PacketParser parser;
    std::uint8_t buffer[512];
    while (running_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 5) <= 0) continue;
      const ssize_t n = ::read(master_, buffer, sizeof(buffer));
      if (n <= 0) continue;
      if (stalled_) continue;  // the line is dead: swallow everything
      parser.feed(std::span<const std::uint8_t>(buffer, static_cast<std::size_t>(n)));
      while (auto packet = parser.next()) {
        // Rebuild the raw bytes for inspection (the parser verified the CRC).
        handle(*packet, dynamixel::make_packet(packet->id, packet->instruction, packet->params));
      }
    }
  }

  int master_ = -1, keep_slave_ = -1;
  std::string slave_path_;
  std::array<std::array<std::uint8_t, kTableSize>, 16> tables_{};
  mutable std::mutex m_;
  std::set<int> missing_, bad_crc_, truncated_;
  std::vector<dynamixel::Bytes> received_;
  std::atomic<bool> running_{true}, stalled_{false};
  std::thread thread_;
};

}  // namespace codex::testing
