#pragma once
// Text from files shown on a terminal.

#include <cstdio>
#include <string>

namespace vild {

// `s` with control characters (and DEL) written as \xNN, so a name read from a file cannot move the cursor, clear
// the screen or break a table row.
inline std::string PrintableName(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace vild
