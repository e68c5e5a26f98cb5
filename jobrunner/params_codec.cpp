#include "params_codec.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "fnv1a.hpp"
#include "json_writer.hpp"

namespace rodflow::jobrunner {

std::string to_json(const RunParams& p) {
  JsonObject j;
  j.number("q", p.aspect_ratio)
      .number("inertial", p.inertial_number)
      .integer("seed", static_cast<long long>(p.seed))
      .integer("particles", static_cast<long long>(p.particles))
      .number("restitution", p.restitution)
      .number("pressure", p.pressure)
      .number("volume_fraction", p.volume_fraction)
      .number("strain_equilibrate", p.strain_equilibrate)
      .number("strain_average", p.strain_average)
      .number("dt_fraction", p.dt_fraction)
      .number("polydispersity", p.polydispersity)
      .number("skin", p.skin)
      .number("sample_strain", p.sample_strain)
      .number("controller_time", p.controller_time)
      .number("controller_gain", p.controller_gain)
      .number("overlap_limit", p.overlap_limit)
      .integer("theta_bins", p.theta_bins)
      .integer("profile_bins", p.profile_bins)
      .string("path", p.path == PathChoice::Rod ? "rod" : "auto")
      .integer("dissipation_map", p.dissipation_map == DissipationMapMode::On ? 1 : 0)
      .integer("map_band_rings", p.map_band_rings)
      .integer("map_cap_rings", p.map_cap_rings);
  // Automatic stopping only when asked for, so that fixed-protocol tasks
  // keep their canonical form.
  if (p.target_error > 0.0) {
    j.number("target_error", p.target_error)
        .string("target_quantity", p.target_quantity)
        .number("strain_max", p.strain_max);
  }
  // Snapshots likewise: tasks without them keep their hash.
  if (p.snapshot_strain > 0.0) j.number("snapshot_strain", p.snapshot_strain);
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
    if (depth_ != 1) return fail("a " + std::string(depth_ == 0 ? "scalar" : "nested value") +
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

// The keys to_json writes, in its order; the last three only with a target
// error, snapshot_strain only when snapshots are on.
constexpr const char* kKnownKeys[] = {
    "q", "inertial", "seed", "particles", "restitution", "pressure", "volume_fraction",
    "strain_equilibrate", "strain_average", "dt_fraction", "polydispersity", "skin",
    "sample_strain", "controller_time", "controller_gain", "overlap_limit", "theta_bins",
    "profile_bins", "path", "dissipation_map", "map_band_rings", "map_cap_rings",
    "target_error", "target_quantity", "strain_max", "snapshot_strain"};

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
    bool ok = false;
    for (const char* k : kKnownKeys) ok = ok || key == k;
    if (!ok) throw ParameterError("unknown task parameter '" + key + "' (= " + shown(value) + ")");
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
      if (std::isfinite(x) && std::floor(x) == x && x >= lo && x <= hi) {
        dst = static_cast<T>(x);
        return;
      }
    }
    throw ParameterError(std::string("task parameter ") + key + " = " + shown(*it) +
                         " must be an integer in [" + json_number(lo) + ", " + json_number(hi) +
                         "]");
  };
  num("q", p.aspect_ratio);
  num("inertial", p.inertial_number);
  integer("seed", p.seed, 0, 18446744073709551615.0);
  integer("particles", p.particles, 0, 1e15);
  num("restitution", p.restitution);
  num("pressure", p.pressure);
  num("volume_fraction", p.volume_fraction);
  num("strain_equilibrate", p.strain_equilibrate);
  num("strain_average", p.strain_average);
  num("dt_fraction", p.dt_fraction);
  num("polydispersity", p.polydispersity);
  num("skin", p.skin);
  num("sample_strain", p.sample_strain);
  num("controller_time", p.controller_time);
  // Tasks written before the strain-based loop existed ran the elastic loop only.
  if (!j.contains("controller_gain")) p.controller_gain = 0.0;
  num("controller_gain", p.controller_gain);
  num("overlap_limit", p.overlap_limit);
  integer("theta_bins", p.theta_bins, -2147483648.0, 2147483647.0);
  integer("profile_bins", p.profile_bins, -2147483648.0, 2147483647.0);
  int map = 0;
  integer("dissipation_map", map, 0, 1);
  p.dissipation_map = map != 0 ? DissipationMapMode::On : DissipationMapMode::Off;
  integer("map_band_rings", p.map_band_rings, -2147483648.0, 2147483647.0);
  integer("map_cap_rings", p.map_cap_rings, -2147483648.0, 2147483647.0);
  num("target_error", p.target_error);
  num("strain_max", p.strain_max);
  num("snapshot_strain", p.snapshot_strain);
  auto text_of = [&](const char* key) -> std::optional<std::string> {
    const auto it = j.find(key);
    if (it == j.end()) return std::nullopt;
    if (!it->is_string())
      throw ParameterError(std::string("task parameter ") + key + " = " + shown(*it) +
                           " is not a string");
    return it->get<std::string>();
  };
  if (auto v = text_of("target_quantity")) p.target_quantity = *v;
  if (auto v = text_of("path")) {
    if (*v != "rod" && *v != "auto")
      throw ParameterError("task parameter path = '" + *v + "': allowed auto, rod");
    p.path = *v == "rod" ? PathChoice::Rod : PathChoice::Auto;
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
