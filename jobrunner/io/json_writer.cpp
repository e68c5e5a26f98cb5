#include "io/json_writer.hpp"

#include <cmath>
#include <cstdio>

namespace rodflow::jobrunner {

std::string json_escape(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";  // JSON has no NaN / inf
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

JsonObject& JsonObject::number(const std::string& key, double value) {
  return raw(key, json_number(value));
}
JsonObject& JsonObject::integer(const std::string& key, long long value) {
  return raw(key, std::to_string(value));
}
JsonObject& JsonObject::string(const std::string& key, const std::string& value) {
  return raw(key, json_escape(value));
}
JsonObject& JsonObject::array(const std::string& key, const std::vector<double>& values) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + json_number(values[i]);
  return raw(key, s + "]");
}
JsonObject& JsonObject::raw(const std::string& key, const std::string& json) {
  items_.push_back(json_escape(key) + ": " + json);
  return *this;
}
std::string JsonObject::str() const {
  std::string s = "{";
  for (std::size_t i = 0; i < items_.size(); ++i) s += (i ? ",\n  " : "\n  ") + items_[i];
  return s + "\n}";
}

}  // namespace rodflow::jobrunner
