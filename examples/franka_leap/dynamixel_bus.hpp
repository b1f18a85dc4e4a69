// Dynamixel Protocol 2.0 transactions over a serial port: PING, READ, WRITE, SYNC_WRITE, SYNC_READ.
// Every failure throws DynamixelError naming the servo: no reply within the timeout, a reply that
// fails its CRC, a truncated reply, or a status packet reporting an error.
#pragma once

#include "dynamixel_protocol.hpp"
#include "serial_port.hpp"

#include <codex/env/backend.hpp>

#include <map>

namespace codex::dynamixel {

class DynamixelError : public HardwareError {
 public:
  DynamixelError(int servo_id, const std::string& what)
      : HardwareError("LEAP hand servo " + std::to_string(servo_id), what), servo_id_(servo_id) {}
  int servo_id() const { return servo_id_; }

 private:
  int servo_id_;
};

struct BusOptions {
  std::chrono::microseconds reply_timeout{20000};  // per expected status packet
};

class DynamixelBus {
 public:
  explicit DynamixelBus(SerialPort& port, BusOptions options = {})
      : port_(&port), options_(options) {}

  // Returns the servo's model number.
  std::uint16_t ping(std::uint8_t id) {
    send(ping_packet(id));
    const Packet p = expect_status(id);
    if (p.params.size() < 1 + 3) throw DynamixelError(id, "PING reply too short");
    return static_cast<std::uint16_t>(read_le(p.params, 1, 2));
  }

  Bytes read(std::uint8_t id, std::uint16_t address, std::uint16_t length) {
    send(read_packet(id, address, length));
    const Packet p = expect_status(id);
    if (p.params.size() != 1u + length)
      throw DynamixelError(id, "READ of " + std::to_string(length) + " bytes at " +
                                   std::to_string(address) + " returned " +
                                   std::to_string(p.params.size() - 1));
    return Bytes(p.params.begin() + 1, p.params.end());
  }

  void write(std::uint8_t id, std::uint16_t address, std::span<const std::uint8_t> data) {
    send(write_packet(id, address, data));
    if (id != kBroadcastId) expect_status(id);
  }
  void write_value(std::uint8_t id, std::uint16_t address, std::uint32_t value, int bytes) {
    Bytes data;
    append_le(data, value, bytes);
    write(id, address, data);
  }

  // No servo replies to a sync write.
  void sync_write(std::uint16_t address, std::uint16_t length,
                  std::span<const SyncWriteItem> items) {
    send(sync_write_packet(address, length, items));
  }

  // One packet out, one status per servo back, in the order asked. Returns each servo's data.
  std::vector<Bytes> sync_read(std::uint16_t address, std::uint16_t length,
                               std::span<const std::uint8_t> ids) {
    send(sync_read_packet(address, length, ids));
    std::map<std::uint8_t, Bytes> got;
    const std::size_t bad_before = parser_.bad_crc_count();
    const auto deadline =
        std::chrono::steady_clock::now() + options_.reply_timeout * static_cast<long>(ids.size());
    while (got.size() < ids.size()) {
      if (auto p = parser_.next()) {
        if (!p->is_status()) continue;
        check_error(*p);
        if (p->params.size() != 1u + length)
          throw DynamixelError(p->id, "SYNC_READ reply carries " +
                                          std::to_string(p->params.size() - 1) + " bytes, not " +
                                          std::to_string(length));
        got[p->id] = Bytes(p->params.begin() + 1, p->params.end());
        continue;
      }
      if (!receive_until(deadline)) break;
    }
    std::vector<Bytes> out;
    for (std::uint8_t id : ids) {
      const auto it = got.find(id);
      if (it == got.end()) {
        if (parser_.bad_crc_count() > bad_before && parser_.last_bad_crc_id() == id)
          throw DynamixelError(id, "SYNC_READ reply failed its CRC check");
        throw DynamixelError(id, missing_reply("SYNC_READ"));
      }
      out.push_back(it->second);
    }
    return out;
  }

  std::size_t bad_crc_count() const { return parser_.bad_crc_count(); }

 private:
  void send(const Bytes& packet) {
    parser_.clear();
    port_->discard_input();
    port_->write_all(packet);
  }

  std::string missing_reply(const char* what) const {
    std::string s = std::string(what) + ": no reply within " +
                    std::to_string(options_.reply_timeout.count() / 1000) + " ms";
    if (parser_.buffered() > 0)
      s += " (" + std::to_string(parser_.buffered()) + " bytes of a partial packet arrived)";
    return s;
  }

  // Reads more bytes into the parser; false once the deadline has passed with nothing new.
  bool receive_until(std::chrono::steady_clock::time_point deadline) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    std::vector<std::uint8_t> bytes;
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - now);
    if (port_->read_some(bytes, left) == 0) return std::chrono::steady_clock::now() < deadline;
    parser_.feed(bytes);
    return true;
  }

  void check_error(const Packet& p) const {
    const StatusError e{p.params.empty() ? std::uint8_t{0} : p.params[0]};
    if (p.params.empty()) throw DynamixelError(p.id, "status packet without an error byte");
    if (!e.ok()) throw DynamixelError(p.id, "status reports: " + e.describe());
  }

  Packet expect_status(std::uint8_t id) {
    const std::size_t bad_before = parser_.bad_crc_count();
    const auto deadline = std::chrono::steady_clock::now() + options_.reply_timeout;
    while (true) {
      if (auto p = parser_.next()) {
        if (!p->is_status() || p->id != id) continue;  // not ours: keep waiting
        check_error(*p);
        return *p;
      }
      if (!receive_until(deadline)) break;
    }
    if (parser_.bad_crc_count() > bad_before)
      throw DynamixelError(id, "reply failed its CRC check");
    throw DynamixelError(id, missing_reply("reply"));
  }

  SerialPort* port_;
  BusOptions options_;
  PacketParser parser_;
};

}  // namespace codex::dynamixel
