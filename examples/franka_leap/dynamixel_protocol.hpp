// Dynamixel Protocol 2.0, written by codex from the ROBOTIS e-Manual facts: packet building
// (header, length, byte stuffing, CRC-16), an incremental status-packet parser that resynchronises
// on garbage, and status / hardware-error decoding. No I/O here: see serial_port.hpp and
// dynamixel_bus.hpp.
//
//   instruction  FF FF FD 00 | ID | LEN_L LEN_H | INST | params | CRC_L CRC_H     LEN = params + 3
//   status       FF FF FD 00 | ID | LEN_L LEN_H | 55   | ERR | params | CRC_L CRC_H
// Byte stuffing: after the header, every FF FF FD in the payload becomes FF FF FD FD (LEN counts
// the extra byte). CRC-16: polynomial 0x8005, initial 0, MSB first, not reflected, no final xor,
// over everything from the header to the last (stuffed) parameter, sent little-endian.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace codex::dynamixel {

using Bytes = std::vector<std::uint8_t>;

inline constexpr std::uint8_t kBroadcastId = 0xFE;
inline constexpr std::array<std::uint8_t, 4> kHeader = {0xFF, 0xFF, 0xFD, 0x00};

enum class Instruction : std::uint8_t {
  kPing = 0x01,
  kRead = 0x02,
  kWrite = 0x03,
  kRegWrite = 0x04,
  kAction = 0x05,
  kFactoryReset = 0x06,
  kReboot = 0x08,
  kClear = 0x10,
  kStatus = 0x55,
  kSyncRead = 0x82,
  kSyncWrite = 0x83,
  kBulkRead = 0x92,
  kBulkWrite = 0x93,
};

inline std::uint16_t crc16(std::span<const std::uint8_t> data, std::uint16_t crc = 0) {
  for (std::uint8_t byte : data) {
    crc ^= static_cast<std::uint16_t>(byte) << 8;
    for (int bit = 0; bit < 8; ++bit)
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x8005)
                           : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}

// Inserts FD after every FF FF FD in the payload (instruction/status byte onwards).
inline Bytes stuff(std::span<const std::uint8_t> payload) {
  Bytes out;
  out.reserve(payload.size() + payload.size() / 3);
  for (std::size_t i = 0; i < payload.size(); ++i) {
    out.push_back(payload[i]);
    if (i >= 2 && payload[i] == 0xFD && payload[i - 1] == 0xFF && payload[i - 2] == 0xFF)
      out.push_back(0xFD);
  }
  return out;
}

// Removes the FD stuffed after every FF FF FD (the exact inverse of stuff()).
inline Bytes unstuff(std::span<const std::uint8_t> payload) {
  Bytes out;
  out.reserve(payload.size());
  for (std::size_t i = 0; i < payload.size(); ++i) {
    out.push_back(payload[i]);
    const std::size_t n = out.size();
    if (n >= 3 && out[n - 1] == 0xFD && out[n - 2] == 0xFF && out[n - 3] == 0xFF &&
        i + 1 < payload.size() && payload[i + 1] == 0xFD)
      ++i;  // skip the stuffing byte
  }
  return out;
}

// A whole packet: header, id, length, then the stuffed [first, params...], then the CRC.
inline Bytes make_packet(std::uint8_t id, std::uint8_t first, std::span<const std::uint8_t> rest) {
  Bytes payload;
  payload.reserve(1 + rest.size());
  payload.push_back(first);
  payload.insert(payload.end(), rest.begin(), rest.end());
  const Bytes stuffed = stuff(payload);
  const std::size_t length = stuffed.size() + 2;  // + CRC
  if (length > 0xFFFF) throw std::length_error("Dynamixel packet longer than 65535 bytes");
  Bytes out(kHeader.begin(), kHeader.end());
  out.push_back(id);
  out.push_back(static_cast<std::uint8_t>(length & 0xFF));
  out.push_back(static_cast<std::uint8_t>(length >> 8));
  out.insert(out.end(), stuffed.begin(), stuffed.end());
  const std::uint16_t crc = crc16(out);
  out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  out.push_back(static_cast<std::uint8_t>(crc >> 8));
  return out;
}

inline Bytes instruction_packet(std::uint8_t id, Instruction inst,
                                std::span<const std::uint8_t> params = {}) {
  return make_packet(id, static_cast<std::uint8_t>(inst), params);
}

inline void append_le(Bytes& out, std::uint32_t value, int bytes) {
  for (int k = 0; k < bytes; ++k)
    out.push_back(static_cast<std::uint8_t>((value >> (8 * k)) & 0xFF));
}
inline std::uint32_t read_le(std::span<const std::uint8_t> in, std::size_t offset, int bytes) {
  std::uint32_t v = 0;
  for (int k = 0; k < bytes; ++k) v |= static_cast<std::uint32_t>(in[offset + k]) << (8 * k);
  return v;
}

inline Bytes ping_packet(std::uint8_t id) { return instruction_packet(id, Instruction::kPing); }

inline Bytes read_packet(std::uint8_t id, std::uint16_t address, std::uint16_t length) {
  Bytes p;
  append_le(p, address, 2);
  append_le(p, length, 2);
  return instruction_packet(id, Instruction::kRead, p);
}

inline Bytes write_packet(std::uint8_t id, std::uint16_t address,
                          std::span<const std::uint8_t> data) {
  Bytes p;
  p.reserve(2 + data.size());
  append_le(p, address, 2);
  p.insert(p.end(), data.begin(), data.end());
  return instruction_packet(id, Instruction::kWrite, p);
}

// One servo's data in a sync write.
struct SyncWriteItem {
  std::uint8_t id = 0;
  Bytes data;  // exactly `length` bytes
};

inline Bytes sync_write_packet(std::uint16_t address, std::uint16_t length,
                               std::span<const SyncWriteItem> items) {
  Bytes p;
  append_le(p, address, 2);
  append_le(p, length, 2);
  for (const auto& item : items) {
    if (item.data.size() != length)
      throw std::invalid_argument("sync write: servo " + std::to_string(item.id) + " has " +
                                  std::to_string(item.data.size()) + " bytes, not " +
                                  std::to_string(length));
    p.push_back(item.id);
    p.insert(p.end(), item.data.begin(), item.data.end());
  }
  return instruction_packet(kBroadcastId, Instruction::kSyncWrite, p);
}

inline Bytes sync_read_packet(std::uint16_t address, std::uint16_t length,
                              std::span<const std::uint8_t> ids) {
  Bytes p;
  p.reserve(4 + ids.size());
  append_le(p, address, 2);
  append_le(p, length, 2);
  p.insert(p.end(), ids.begin(), ids.end());
  return instruction_packet(kBroadcastId, Instruction::kSyncRead, p);
}

// A decoded packet (instruction or status): the id, the first payload byte (instruction, or 0x55
// for status), and the unstuffed bytes after it (for a status: ERR, then the parameters).
struct Packet {
  std::uint8_t id = 0;
  std::uint8_t instruction = 0;
  Bytes params;
  bool is_status() const { return instruction == static_cast<std::uint8_t>(Instruction::kStatus); }
};

// The status packet's error byte: bit 7 = hardware alert (read register 70 for which), bits 0-6 =
// the result of the instruction.
struct StatusError {
  std::uint8_t raw = 0;
  bool hardware_alert() const { return raw & 0x80; }
  int code() const { return raw & 0x7F; }
  bool ok() const { return raw == 0; }
  std::string describe() const {
    static const char* codes[] = {"none",
                                  "result fail",
                                  "instruction error",
                                  "CRC error",
                                  "data range error",
                                  "data length error",
                                  "data limit error",
                                  "access error"};
    std::string s = code() <= 7 ? codes[code()] : "unknown error " + std::to_string(code());
    if (hardware_alert()) s = (code() ? s + ", " : std::string()) + "hardware alert";
    return s;
  }
};

// Register 70 (Hardware Error Status) bits.
inline std::string describe_hardware_error(std::uint8_t bits) {
  std::string s;
  const auto add = [&](int bit, const char* what) {
    if (bits & (1 << bit)) s += (s.empty() ? "" : ", ") + std::string(what);
  };
  add(0, "input voltage");
  add(2, "overheating");
  add(3, "motor encoder");
  add(4, "electrical shock");
  add(5, "overload");
  return s.empty() ? "none" : s;
}

// Incremental parser: feed() bytes as they arrive; next() yields complete packets whose CRC checks.
// Bytes that cannot start a packet are skipped (resynchronising on the next header); a packet with
// a bad CRC is dropped and counted (with its id) so the caller can report it.
class PacketParser {
 public:
  static constexpr std::size_t kMaxLength = 1024;  // longer LEN fields are treated as garbage

  void feed(std::span<const std::uint8_t> bytes) {
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  }

  std::optional<Packet> next() {
    while (true) {
      // Find a header.
      std::size_t start = 0;
      while (start + 4 <= buffer_.size() &&
             !(buffer_[start] == 0xFF && buffer_[start + 1] == 0xFF && buffer_[start + 2] == 0xFD &&
               buffer_[start + 3] == 0x00))
        ++start;
      if (start + 4 > buffer_.size()) {
        // Keep a possible partial header at the end.
        const std::size_t keep = std::min<std::size_t>(3, buffer_.size());
        skipped_ += buffer_.size() - keep;
        buffer_.erase(buffer_.begin(), buffer_.end() - static_cast<long>(keep));
        return std::nullopt;
      }
      skipped_ += start;
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<long>(start));
      if (buffer_.size() < 7) return std::nullopt;
      const std::size_t length = buffer_[5] | (static_cast<std::size_t>(buffer_[6]) << 8);
      if (length < 3 || length > kMaxLength) {  // not a real packet: skip this header
        buffer_.erase(buffer_.begin());
        ++skipped_;
        continue;
      }
      if (buffer_.size() < 7 + length) return std::nullopt;
      const std::span<const std::uint8_t> whole(buffer_.data(), 7 + length);
      const std::uint16_t expected = crc16(whole.first(whole.size() - 2));
      const std::uint16_t got =
          static_cast<std::uint16_t>(whole[whole.size() - 2] | (whole[whole.size() - 1] << 8));
      if (expected != got) {
        last_bad_crc_id_ = buffer_[4];
        ++bad_crc_;
        buffer_.erase(buffer_.begin());  // resynchronise after this header
        continue;
      }
      Packet p;
      p.id = buffer_[4];
      const Bytes payload = unstuff(whole.subspan(7, length - 2));
      p.instruction = payload.empty() ? 0 : payload[0];
      p.params.assign(payload.begin() + (payload.empty() ? 0 : 1), payload.end());
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<long>(7 + length));
      return p;
    }
  }

  void clear() { buffer_.clear(); }
  std::size_t buffered() const { return buffer_.size(); }
  std::size_t bad_crc_count() const { return bad_crc_; }
  std::optional<std::uint8_t> last_bad_crc_id() const { return last_bad_crc_id_; }
  std::size_t skipped_bytes() const { return skipped_; }

 private:
  Bytes buffer_;
  std::size_t bad_crc_ = 0, skipped_ = 0;
  std::optional<std::uint8_t> last_bad_crc_id_;
};

// Status packet bytes (what a servo sends), for simulated buses.
inline Bytes status_packet(std::uint8_t id, std::uint8_t error,
                           std::span<const std::uint8_t> params = {}) {
  Bytes rest;
  rest.push_back(error);
  rest.insert(rest.end(), params.begin(), params.end());
  return make_packet(id, static_cast<std::uint8_t>(Instruction::kStatus), rest);
}

}  // namespace codex::dynamixel
