// Minimal JSON object writer: flat keys, numbers, strings, arrays of numbers.
// Numbers are written with 17 significant digits so that they round-trip.
#pragma once

#include <string>
#include <vector>

namespace rodflow::jobrunner {

class JsonObject {
 public:
  JsonObject& number(const std::string& key, double value);
  JsonObject& integer(const std::string& key, long long value);
  JsonObject& string(const std::string& key, const std::string& value);
  JsonObject& array(const std::string& key, const std::vector<double>& values);
  JsonObject& raw(const std::string& key, const std::string& json);
  std::string str() const;

 private:
  std::vector<std::string> items_;
};

std::string json_escape(const std::string& s);
std::string json_number(double x);

}  // namespace rodflow::jobrunner
