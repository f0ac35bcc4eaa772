// Numbers and text as quadplan writes them into files and messages: value limits, numbers that
// read back exactly, and user text made safe to print.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace quadplan {

// The values a number may take: [lo, hi] in `unit`, or (lo, hi] when `lo_open`. Every numeric
// scenario field has one, so that no accepted value can make a run crash, hang or overflow.
struct Limits {
  double lo = 0.0;
  double hi = 0.0;
  const char* unit = "";  // "m", "Hz", ...; empty for counts
  bool lo_open = false;   // (lo, ...: lo itself is refused
  bool hi_open = false;   // ..., hi): hi itself is refused
};

// "[1, 10000] Hz", "(0, 100] m", "[1, 4096]".
std::string limits_text(const Limits& limits);
// A number for messages: integers in full up to 1e7, else three digits ("4.1e12", "1e-5").
std::string pretty_number(double value);
bool within(double value, const Limits& limits);
// The shortest text that reads back as the same double ("0.1", "1e-06", "700"): for files.
std::string format_number(double value);

// The offset of the first byte of `text` that is not valid UTF-8, or npos when it all is.
std::size_t invalid_utf8_at(std::string_view text);
// `text` for a message: bytes of invalid UTF-8 and control characters written as \xNN.
std::string printable(std::string_view text);

}  // namespace quadplan
