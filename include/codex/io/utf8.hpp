// Text from outside (a server's reply, a file) made safe to keep in JSON and to print: invalid
// UTF-8 replaced, and cut to a length on a character boundary, never inside a character.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace codex::io {

// The length in bytes of the valid UTF-8 sequence at the start of s (1 to 4), or 0 when s does not
// start with one (a stray continuation byte, an overlong form, a surrogate, beyond U+10FFFF, or a
// sequence cut short).
inline std::size_t utf8_sequence_length(std::string_view s) {
  if (s.empty()) return 0;
  const auto b = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char c = b(0);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;  // no overlong forms
    if (c == 0xED) hi = 0x9F;  // no surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;  // at most U+10FFFF
  } else {
    return 0;
  }
  if (s.size() < n || b(1) < lo || b(1) > hi) return 0;
  for (std::size_t i = 2; i < n; ++i)
    if (b(i) < 0x80 || b(i) > 0xBF) return 0;
  return n;
}

// `text` as valid UTF-8 of at most `max_bytes` bytes (an ellipsis "…" marks a cut, within the
// limit): each invalid byte becomes U+FFFD, and a cut never splits a character.
inline std::string sanitize_utf8(std::string_view text,
                                 std::size_t max_bytes = std::string::npos) {
  static constexpr std::string_view kReplacement = "\xEF\xBF\xBD", kEllipsis = "\xE2\x80\xA6";
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_sequence_length(text.substr(i));
    if (n) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      out.append(kReplacement);
      ++i;
    }
  }
  if (out.size() <= max_bytes) return out;
  // Cut on a character boundary (never before a continuation byte 10xxxxxx), leaving room for
  // the ellipsis.
  std::size_t cut = max_bytes >= kEllipsis.size() ? max_bytes - kEllipsis.size() : 0;
  while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;
  out.resize(cut);
  if (max_bytes >= kEllipsis.size()) out.append(kEllipsis);
  return out;
}

}  // namespace codex::io
