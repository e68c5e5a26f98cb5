#include "cli/checks.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace rodflow::jobrunner {

std::string number_text(double v, const char* f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c == '\n' || c == '\t' || (c >= 0x20 && c != 0x7f)) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  return out;
}

CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const std::string bad = "'" + printable(text) + "' is not allowed: " + range;
        if (text.empty()) return bad;
        std::size_t k = 0;
        if (text[0] == '-' || text[0] == '+') k = 1;
        if (k == text.size()) return bad;
        for (std::size_t i = k; i < text.size(); ++i)
          if (text[i] < '0' || text[i] > '9') return bad;
        errno = 0;
        char* end = nullptr;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (errno == ERANGE || *end != '\0' || v < lo || v > hi) return bad;
        return {};
      },
      range);
}

CLI::Validator real_in(double lo, double hi, bool lo_open, bool hi_open) {
  const std::string range = std::string("a finite number in ") + (lo_open ? "(" : "[") +
                            number_text(lo, "%.10g") + ", " + number_text(hi, "%.10g") + (hi_open ? ")" : "]");
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool ok = !text.empty() && *end == '\0' && std::isfinite(v) &&
                        (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
        return ok ? std::string() : "'" + printable(text) + "' is not allowed: " + range;
      },
      range);
}

CLI::Validator finite_real() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (!text.empty() && *end == '\0' && std::isfinite(v)) return {};
        return "'" + printable(text) + "' is not allowed: a finite number";
      },
      "a finite number");
}

CLI::Validator non_empty() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? "an empty name is not allowed: give a file or directory name"
                            : std::string();
      },
      "non-empty");
}

}  // namespace rodflow::jobrunner
