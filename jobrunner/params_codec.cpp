#include "params_codec.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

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
  return j.str();
}

std::map<std::string, std::string> parse_flat_json(const std::string& s) {
  std::map<std::string, std::string> out;
  std::size_t i = 0;
  auto skip = [&] {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  };
  auto expect = [&](char c) {
    skip();
    if (i >= s.size() || s[i] != c)
      throw std::runtime_error(std::string("malformed JSON: expected '") + c + "'");
    ++i;
  };
  auto string_token = [&] {
    expect('"');
    std::string v;
    // The escapes json_escape writes: \" \\ \n \t and \u00XX.
    while (i < s.size() && s[i] != '"') {
      if (s[i] != '\\' || i + 1 >= s.size()) {
        v += s[i++];
        continue;
      }
      const char e = s[i + 1];
      i += 2;
      if (e == 'n') {
        v += '\n';
      } else if (e == 't') {
        v += '\t';
      } else if (e == 'u') {
        if (i + 4 > s.size()) throw std::runtime_error("malformed JSON: short \\u escape");
        const unsigned long code = std::strtoul(s.substr(i, 4).c_str(), nullptr, 16);
        if (code > 0x7f) throw std::runtime_error("JSON: only ASCII \\u escapes are read");
        v += static_cast<char>(code);
        i += 4;
      } else {
        v += e;
      }
    }
    expect('"');
    return v;
  };
  expect('{');
  skip();
  if (i < s.size() && s[i] == '}') return out;
  while (true) {
    const std::string key = string_token();
    expect(':');
    skip();
    std::string value;
    if (i < s.size() && s[i] == '"') {
      value = string_token();
    } else {
      while (i < s.size() && s[i] != ',' && s[i] != '}') value += s[i++];
      while (!value.empty() && std::isspace(static_cast<unsigned char>(value.back())))
        value.pop_back();
    }
    out[key] = value;
    skip();
    if (i < s.size() && s[i] == ',') {
      ++i;
      continue;
    }
    expect('}');
    break;
  }
  return out;
}

RunParams params_from_json(const std::string& json) {
  const auto kv = parse_flat_json(json);
  RunParams p;
  auto num = [&](const std::string& key, double& dst) {
    auto it = kv.find(key);
    if (it == kv.end()) return;
    char* end = nullptr;
    dst = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end != '\0')
      throw ParameterError("task parameter " + key + " = '" + it->second + "' is not a number");
  };
  double seed = 1, particles = 1000, theta_bins = 36, profile_bins = 10, map = 0,
         band_rings = 8, cap_rings = 8;
  for (const auto& [key, value] : kv) {
    static const char* known[] = {"q", "inertial", "seed", "particles", "restitution", "pressure",
                                  "volume_fraction", "strain_equilibrate", "strain_average",
                                  "dt_fraction", "polydispersity", "skin", "sample_strain",
                                  "controller_time", "controller_gain", "overlap_limit", "theta_bins",
                                  "profile_bins", "path", "dissipation_map",
                                  "map_band_rings", "map_cap_rings", "target_error",
                                  "target_quantity", "strain_max"};
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (!ok) throw ParameterError("unknown task parameter '" + key + "'");
  }
  num("q", p.aspect_ratio);
  num("inertial", p.inertial_number);
  num("seed", seed);
  num("particles", particles);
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
  if (kv.find("controller_gain") == kv.end()) p.controller_gain = 0.0;
  num("controller_gain", p.controller_gain);
  num("overlap_limit", p.overlap_limit);
  num("theta_bins", theta_bins);
  num("profile_bins", profile_bins);
  num("dissipation_map", map);
  num("map_band_rings", band_rings);
  num("map_cap_rings", cap_rings);
  num("target_error", p.target_error);
  num("strain_max", p.strain_max);
  if (auto it = kv.find("target_quantity"); it != kv.end()) p.target_quantity = it->second;
  p.dissipation_map = map != 0 ? DissipationMapMode::On : DissipationMapMode::Off;
  p.map_band_rings = static_cast<int>(band_rings);
  p.map_cap_rings = static_cast<int>(cap_rings);
  // Integers were written exactly; the seed keeps all 64 bits via strtoull.
  if (auto it = kv.find("seed"); it != kv.end()) p.seed = std::strtoull(it->second.c_str(), nullptr, 10);
  p.particles = static_cast<std::size_t>(particles);
  p.theta_bins = static_cast<int>(theta_bins);
  p.profile_bins = static_cast<int>(profile_bins);
  if (auto it = kv.find("path"); it != kv.end()) {
    if (it->second != "rod" && it->second != "auto")
      throw ParameterError("task parameter path = '" + it->second + "': allowed auto, rod");
    p.path = it->second == "rod" ? PathChoice::Rod : PathChoice::Auto;
  }
  (void)seed;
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
