#include "io/params_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "io/fnv1a.hpp"
#include "io/json_writer.hpp"
#include "sim/run_parameters.hpp"

namespace rodflow::jobrunner {

std::string to_json(const RunParams& p) {
  // The vocabulary's order and hash rules (run_parameters.hpp): tasks keep
  // their canonical form, and so their hash, across versions.
  JsonObject j;
  for (const auto& info : kParameters) {
    if (!in_canonical_json(info, p)) continue;
    const std::string key(info.key);
    switch (info.kind) {
      case ParamKind::Real:
        j.number(key, get_number(p, info));
        break;
      case ParamKind::Integer:
        j.integer(key, get_integer(p, info));
        break;
      case ParamKind::Switch:  // 0 or 1
        j.integer(key, info.get_text(p) == "1" ? 1 : 0);
        break;
      case ParamKind::Choice:
        j.string(key, info.get_text(p));
        break;
    }
  }
  return j.str();
}

namespace {

// SAX handler of parse_flat_json: a flat object of scalars; each value is
// kept as its text (strings decoded, numbers exactly as written, so that a
// checksum over what was written is also one over what is read).
class FlatObjectHandler : public nlohmann::json_sax<nlohmann::json> {
 public:
  explicit FlatObjectHandler(std::map<std::string, std::string>& out) : out_(out) {}
  std::string error;

  bool start_object(std::size_t) override {
    if (depth_++ == 0) return true;
    return fail("the value of '" + key_ + "' is an object: only a flat object is read");
  }
  bool end_object() override { return --depth_ >= 0; }
  bool start_array(std::size_t) override {
    if (depth_ == 0) return fail("an array, expected an object");
    return fail("the value of '" + key_ + "' is an array: only a flat object is read");
  }
  bool end_array() override { return false; }
  bool key(string_t& k) override {
    if (out_.count(k)) return fail("duplicate key '" + k + "'");
    key_ = k;
    return true;
  }
  bool null() override { return value("null"); }
  bool boolean(bool v) override { return value(v ? "true" : "false"); }
  // Negative integers arrive here; "-0" too, as 0.
  bool number_integer(number_integer_t v) override {
    return value(v == 0 ? "-0" : std::to_string(v));
  }
  bool number_unsigned(number_unsigned_t v) override { return value(std::to_string(v)); }
  bool number_float(number_float_t, const string_t& text) override { return value(text); }
  bool string(string_t& v) override { return value(v); }
  bool binary(binary_t&) override { return fail("binary value"); }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& e) override {
    if (error.empty())
      error = "malformed JSON at byte " + std::to_string(position) + ": " + e.what();
    return false;
  }

 private:
  bool value(const std::string& v) {
    if (depth_ != 1)
      return fail("a " + std::string(depth_ == 0 ? "scalar" : "nested value") +
                  ", expected a flat object");
    out_[key_] = v;
    return true;
  }
  bool fail(const std::string& why) {
    if (error.empty()) error = "JSON: " + why;
    return false;
  }
  std::map<std::string, std::string>& out_;
  std::string key_;
  int depth_ = 0;
};

}  // namespace

std::map<std::string, std::string> parse_flat_json(const std::string& s) {
  std::map<std::string, std::string> out;
  FlatObjectHandler handler(out);
  const bool ok = nlohmann::json::sax_parse(s, &handler);
  if (!ok) throw std::runtime_error(handler.error.empty() ? "malformed JSON" : handler.error);
  return out;
}

namespace {

std::string shown(const nlohmann::json& v) {
  return v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

RunParams params_from_json(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ParameterError(std::string("task parameters are not valid JSON: ") + e.what());
  }
  if (!j.is_object())
    throw ParameterError("task parameters must be a JSON object, got " +
                         std::string(j.type_name()));
  for (const auto& [key, value] : j.items()) {
    if (find_parameter(key) == nullptr)
      throw ParameterError("unknown task parameter '" + key + "' (= " + shown(value) + ")");
  }
  RunParams p;
  auto num = [&](const char* key, double& dst) {
    const auto it = j.find(key);
    if (it == j.end()) return;
    if (!it->is_number())
      throw ParameterError(std::string("task parameter ") + key + " = " + shown(*it) +
                           " is not a number");
    dst = it->get<double>();
  };
  // Integers: a JSON integer (or a number with an integral value) in [lo, hi].
  auto integer = [&](const char* key, auto& dst, double lo, double hi) {
    const auto it = j.find(key);
    if (it == j.end()) return;
    using T = std::remove_reference_t<decltype(dst)>;
    if (it->is_number_unsigned()) {
      const auto u = it->get<std::uint64_t>();
      if (static_cast<double>(u) <= hi) {
        dst = static_cast<T>(u);
        return;
      }
    } else if (it->is_number_integer()) {
      const auto v = it->get<std::int64_t>();
      if (static_cast<double>(v) >= lo) {
        dst = static_cast<T>(v);
        return;
      }
    } else if (it->is_number_float()) {
      const double x = it->get<double>();
      // x < hi + 1 (not x <= hi): the largest uint64 rounds up to 2^64 as
      // a double, which must not be converted.
      if (std::isfinite(x) && std::floor(x) == x && x >= lo && x < hi + 1.0) {
        dst = static_cast<T>(x);
        return;
      }
    }
    throw ParameterError(std::string("task parameter ") + key + " = " + shown(*it) +
                         " must be an integer in [" + json_number(lo) + ", " + json_number(hi) +
                         "]");
  };
  // Keys missing from stored JSON keep the default, or the value older
  // versions meant by their absence (legacy_default).
  for (const auto& info : kParameters) {
    const std::string key(info.key);
    if (!j.contains(key)) {
      if (!std::isnan(info.legacy_default)) set_number(p, info, info.legacy_default);
      continue;
    }
    if (info.kind == ParamKind::Real) {
      double x = 0.0;
      num(key.c_str(), x);
      set_number(p, info, x);
    } else if (info.kind == ParamKind::Integer) {
      std::visit(
          [&](auto m) {
            if constexpr (!std::is_same_v<decltype(m), std::monostate>) {
              using T = std::remove_reference_t<decltype(p.*m)>;
              // The JSON-level bounds are the field type's; validate() then
              // checks the physical range.
              const double lo =
                  std::is_signed_v<T> ? static_cast<double>(std::numeric_limits<T>::min()) : 0.0;
              const double hi = static_cast<double>(std::numeric_limits<T>::max());
              integer(key.c_str(), p.*m, lo, hi);
            }
          },
          info.member);
    } else if (info.kind == ParamKind::Switch) {
      int on = 0;
      integer(key.c_str(), on, 0, 1);
      info.set_text(p, on != 0 ? "1" : "0");
    }
  }
  auto text_of = [&](const char* key) -> std::optional<std::string> {
    const auto it = j.find(key);
    if (it == j.end()) return std::nullopt;
    if (!it->is_string())
      throw ParameterError(std::string("task parameter ") + key + " = " + shown(*it) +
                           " is not a string");
    return it->get<std::string>();
  };
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Choice) continue;
    const std::string key(info.key);
    if (auto v = text_of(key.c_str()); v && !info.set_text(p, *v))
      throw ParameterError("task parameter " + key + " = '" + *v + "': allowed " + info.choices());
  }
  validate(p);
  return p;
}

std::string params_hash(const RunParams& p) {
  const std::string s = to_json(p);
  const std::uint64_t h = fnv1a(kFnvOffset, s.data(), s.size());
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace rodflow::jobrunner
