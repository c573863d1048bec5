// Text from files (node, joint, animation and material names, SPEC case names, parser messages)
// made safe to print: a name must not move the cursor, retitle or recolour a terminal.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace skinray {

// `text` with every control character (C0, DEL, the C1 range U+0080..U+009F) and every byte
// that is not part of valid UTF-8 replaced by a visible escape ("\x1b"); the rest of UTF-8
// (accents, CJK, emoji) is kept as it is.
inline std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto escape = [&out](unsigned code) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "\\x%02x", code);
    out += hex;
  };
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char lead = static_cast<unsigned char>(text[i]);
    if (lead < 0x80) {
      if (lead < 0x20 || lead == 0x7F)
        escape(lead);
      else
        out += static_cast<char>(lead);
      ++i;
      continue;
    }
    // A UTF-8 sequence: its length from the lead byte, then continuation bytes 10xxxxxx.
    const std::size_t length = lead >= 0xC2 && lead <= 0xDF   ? 2
                               : lead >= 0xE0 && lead <= 0xEF ? 3
                               : lead >= 0xF0 && lead <= 0xF4 ? 4
                                                              : 0;
    unsigned code = length == 2 ? lead & 0x1Fu : length == 3 ? lead & 0x0Fu : lead & 0x07u;
    bool valid = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) {
      const unsigned char next = static_cast<unsigned char>(text[i + k]);
      valid = (next & 0xC0) == 0x80;
      code = code << 6 | (next & 0x3Fu);
    }
    // Overlong forms, surrogates and code points past U+10FFFF are not valid UTF-8 either.
    valid = valid && !(length == 3 && code < 0x800) && !(length == 4 && code < 0x10000) &&
            !(code >= 0xD800 && code <= 0xDFFF) && code <= 0x10FFFF;
    if (!valid) {
      escape(lead);
      ++i;
    } else {
      if (code <= 0x9F)  // U+0080..U+009F: the C1 controls (CSI, OSC, ...)
        escape(code);
      else
        out.append(text.substr(i, length));
      i += length;
    }
  }
  return out;
}

}  // namespace skinray
