// RunParams <-> canonical JSON (jobrunner/io/params_codec.hpp): the task hash of
// existing tasks is frozen (hashes computed with the hand-written reader's
// release, edf51cf), the JSON read back equals what was written, strings
// with escapes parse as JSON says, bad input is rejected naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "io/params_codec.hpp"
#include "sim/run_parameters.hpp"
#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {
namespace {

RunParams rods_slow() {
  RunParams p;
  p.q = 2.0;
  p.inertial = 3.1622776601683794e-3;
  p.seed = 7;
  p.particles = 250;
  return p;
}
RunParams with_target() {
  RunParams p;
  p.q = 1.05;
  p.target_error = 0.002;
  p.target_quantity = "phi";
  p.strain_max = 60;
  return p;
}
RunParams with_map() {
  RunParams p;
  p.q = 3.0;
  p.dissipation_map = DissipationMapMode::On;
  p.map_band_rings = 6;
  p.map_cap_rings = 4;
  p.volume_fraction = 0.55;
  p.path = PathChoice::Rod;
  p.controller_gain = 0.0;
  return p;
}

// Committed campaigns and databases name tasks by these: they must never change.
TEST(ParamsCodec, TaskHashesAreFrozen) {
  EXPECT_EQ(params_hash(RunParams{}), "77b6a649d34b4d91");
  EXPECT_EQ(params_hash(rods_slow()), "4b2c3ad4abf1686b");
  EXPECT_EQ(params_hash(with_target()), "59209abfb5198bb8");
  EXPECT_EQ(params_hash(with_map()), "e7eba068f3cd73fd");
}

TEST(ParamsCodec, SnapshotsEnterTheCanonicalFormOnlyWhenOn) {
  RunParams p = rods_slow();
  p.snapshot_strain = 0.0;
  EXPECT_EQ(to_json(p).find("snapshot_strain"), std::string::npos);
  EXPECT_EQ(params_hash(p), "4b2c3ad4abf1686b");
  p.snapshot_strain = 0.5;
  EXPECT_NE(to_json(p).find("\"snapshot_strain\": 0.5"), std::string::npos);
  EXPECT_NE(params_hash(p), "4b2c3ad4abf1686b");
  EXPECT_EQ(params_from_json(to_json(p)).snapshot_strain, 0.5);
}

// damping_mass = pair enters the canonical form (a task of its own); the
// default "mean" leaves every hash as it was.
TEST(ParamsCodec, PairDampingEntersTheCanonicalFormOnlyWhenChosen) {
  RunParams p = rods_slow();
  p.damping_mass = DampingMass::Mean;
  EXPECT_EQ(params_hash(p), "4b2c3ad4abf1686b");
  p.damping_mass = DampingMass::Pair;
  EXPECT_NE(to_json(p).find("\"damping_mass\": \"pair\""), std::string::npos) << to_json(p);
  EXPECT_NE(params_hash(p), "4b2c3ad4abf1686b");
  EXPECT_EQ(params_from_json(to_json(p)).damping_mass, DampingMass::Pair);
  EXPECT_EQ(params_hash(params_from_json(to_json(p))), params_hash(p));
  // Stored JSON naming the default reads as the default.
  std::string with_mean = to_json(rods_slow());
  with_mean.insert(with_mean.size() - 1, ", \"damping_mass\": \"mean\"");
  EXPECT_EQ(params_hash(params_from_json(with_mean)), "4b2c3ad4abf1686b");
  // A name not allowed is refused naming it and the allowed ones.
  std::string bad = to_json(rods_slow());
  bad.insert(bad.size() - 1, ", \"damping_mass\": \"reduced\"");
  try {
    params_from_json(bad);
    ADD_FAILURE() << "accepted damping_mass = reduced";
  } catch (const ParameterError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("damping_mass = 'reduced'"), std::string::npos) << what;
    EXPECT_NE(what.find("mean, pair"), std::string::npos) << what;
  }
}

void expect_equal(const RunParams& a, const RunParams& b) {
  EXPECT_EQ(to_json(a), to_json(b));
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.inertial, b.inertial);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.particles, b.particles);
  EXPECT_EQ(a.polydispersity, b.polydispersity);
  EXPECT_EQ(a.skin, b.skin);
  EXPECT_EQ(a.controller_gain, b.controller_gain);
  EXPECT_EQ(a.target_error, b.target_error);
  EXPECT_EQ(a.target_quantity, b.target_quantity);
  EXPECT_EQ(a.strain_max, b.strain_max);
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.dissipation_map, b.dissipation_map);
  EXPECT_EQ(a.map_band_rings, b.map_band_rings);
  EXPECT_EQ(a.map_cap_rings, b.map_cap_rings);
  EXPECT_EQ(a.snapshot_strain, b.snapshot_strain);
  EXPECT_EQ(a.damping_mass, b.damping_mass);
}

// The canonical form is the vocabulary's: its keys in table order, those
// of automatic stopping, snapshots and friction only when on.
TEST(ParamsCodec, CanonicalKeysFollowTheVocabulary) {
  RunParams p = with_target();
  p.snapshot_strain = 0.5;
  p.strain_steady_min = 2.0;
  p.friction = 0.3;  // (and with it the tangential law's parameters)
  p.damping_mass = DampingMass::Pair;
  const std::string json = to_json(p);
  std::size_t at = 0;
  for (const auto& info : kParameters) {
    std::string quoted = "\"";
    quoted += info.key;
    quoted += "\":";
    const auto k = json.find(quoted);
    ASSERT_NE(k, std::string::npos) << info.key;
    EXPECT_GT(k, at) << info.key << " out of order in " << json;
    at = k;
  }
  const std::string plain = to_json(RunParams{});
  for (const char* off :
       {"target_error", "target_quantity", "strain_max", "snapshot_strain", "strain_steady_min",
        "friction", "tangential_stiffness", "tangential_damping", "damping_mass"})
    EXPECT_EQ(plain.find(off), std::string::npos) << off;
  // Every number survives the round trip at a value other than its default.
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real) continue;
    RunParams q = with_target();
    const double lo = std::isfinite(info.lo.value) ? info.lo.value : 0.0;
    const double hi = std::isfinite(info.hi.value) ? info.hi.value : lo + 2.0;
    double v = lo + 0.37 * (hi - lo);
    if (info.key == "sample_strain" || info.key == "strain_average") v = 0.75;
    if (info.key == "strain_max") v = 61.5;
    if (info.key == "q") v = 1.3;
    set_number(q, info, v);
    if (info.key == "snapshot_strain") q.snapshot_strain = 0.25;
    if (info.hash == InHash::WithFriction) q.friction = 0.5;
    const RunParams back = params_from_json(to_json(q));
    EXPECT_EQ(get_number(back, info), get_number(q, info)) << info.key;
  }
}

TEST(ParamsCodec, RoundTripEqualsTheParameters) {
  RunParams big_seed = rods_slow();
  big_seed.seed = 9007199254740993ULL;  // 2^53 + 1: not a double, kept exactly
  RunParams snap = with_map();
  snap.snapshot_strain = 0.25;
  RunParams wait = with_target();
  wait.strain_steady_min = 5.0;
  for (const RunParams& p :
       {RunParams{}, rods_slow(), with_target(), with_map(), big_seed, snap, wait})
    expect_equal(p, params_from_json(to_json(p)));
}

// Random valid parameters (every number drawn inside its range, automatic
// stopping, friction, snapshots and the dissipation map switched on at
// random): the JSON read back writes the same JSON, so the task hash is the
// same, and every field is the one written, bit for bit.
TEST(ParamsCodec, RandomValidParametersRoundTripWithTheirHash) {
  std::mt19937_64 rng(27);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int accepted = 0;
  for (int draw = 0; draw < 400; ++draw) {
    RunParams p;
    for (const auto& info : kParameters) {
      if (info.kind != ParamKind::Real && info.kind != ParamKind::Integer) continue;
      const double lo = info.lo.value;
      const double hi = std::isfinite(info.hi.value) ? info.hi.value : lo + 100.0;
      double v = lo + (0.001 + 0.998 * u(rng)) * (hi - lo);
      if (info.kind == ParamKind::Integer) v = std::floor(lo + u(rng) * std::min(hi - lo, 50.0));
      set_number(p, info, v);
    }
    p.seed = rng() >> 1;  // any seed up to 2^63 - 1
    p.particles = 2000;
    p.q = 1.0 + 2.0 * u(rng);
    p.sample_strain = p.strain_average * u(rng) / 120.0;
    p.target_error = u(rng) < 0.5 ? 0.0 : 0.001 + u(rng);
    p.strain_max = p.strain_average + 200.0 * u(rng) + 1.0;
    p.strain_steady_min = u(rng) < 0.7 ? 0.0 : u(rng);
    p.friction = u(rng) < 0.5 ? 0.0 : p.friction;
    p.snapshot_strain = u(rng) < 0.7 ? 0.0 : 1.0 + u(rng);
    p.dissipation_map = u(rng) < 0.5 ? DissipationMapMode::On : DissipationMapMode::Off;
    p.path = u(rng) < 0.5 ? PathChoice::Rod : PathChoice::Auto;
    p.damping_mass = u(rng) < 0.5 ? DampingMass::Pair : DampingMass::Mean;
    try {
      validate(p);
    } catch (const ParameterError&) {
      continue;  // a combination the run refuses: not a task
    }
    ++accepted;
    const std::string json = to_json(p);
    const RunParams back = params_from_json(json);
    ASSERT_EQ(to_json(back), json);
    EXPECT_EQ(params_hash(back), params_hash(p));
    for (const auto& info : kParameters) {
      if (!in_canonical_json(info, p)) continue;
      if (info.kind == ParamKind::Real) {
        EXPECT_EQ(get_number(back, info), get_number(p, info)) << info.key << " in " << json;
      } else if (info.kind == ParamKind::Integer) {
        EXPECT_EQ(get_integer(back, info), get_integer(p, info)) << info.key << " in " << json;
      }
    }
    EXPECT_EQ(back.path, p.path);
    EXPECT_EQ(back.dissipation_map, p.dissipation_map);
  }
  EXPECT_GE(accepted, 100) << "too few valid draws to test anything";
}

// JSON written before the strain-based loop had no controller_gain: those
// tasks ran the elastic loop only (gain 0), whatever today's default is.
TEST(ParamsCodec, OldJsonWithoutControllerGainMeansGainZero) {
  std::string json = to_json(RunParams{});
  const auto at = json.find("  \"controller_gain\": 1,\n");
  ASSERT_NE(at, std::string::npos);
  json.erase(at, std::string("  \"controller_gain\": 1,\n").size());
  const RunParams p = params_from_json(json);
  EXPECT_EQ(p.controller_gain, 0.0);
  // Flat, compact, other key order: still JSON, still read.
  const RunParams q = params_from_json(R"({"seed":3,"q":2,"particles":500})");
  EXPECT_EQ(q.seed, 3u);
  EXPECT_EQ(q.q, 2.0);
  EXPECT_EQ(q.particles, 500u);
}

TEST(ParamsCodec, StringsFollowJsonEscapes) {
  // \u0070\u0068\u0069 is "phi": escapes decode before validation.
  const RunParams p = params_from_json(
      R"({"target_error": 0.01, "target_quantity": "\u0070\u0068\u0069", "path": "r\u006fd"})");
  EXPECT_EQ(p.target_quantity, "phi");
  EXPECT_EQ(p.path, PathChoice::Rod);
  // The flat reader keeps quotes, backslashes and non-ASCII escapes (UTF-8).
  const auto kv = parse_flat_json(R"({"a": "say \"hi\"", "b": "C:\\dir\\f", "c": "\u00e9\u4e2d",
                                      "d": "tab\there", "e": 1.50, "f": -0, "g": null})");
  EXPECT_EQ(kv.at("a"), "say \"hi\"");
  EXPECT_EQ(kv.at("b"), "C:\\dir\\f");
  EXPECT_EQ(kv.at("c"), "\xc3\xa9\xe4\xb8\xad");
  EXPECT_EQ(kv.at("d"), "tab\there");
  EXPECT_EQ(kv.at("e"), "1.50");  // numbers exactly as written (checksums of result files)
  EXPECT_EQ(kv.at("f"), "-0");
  EXPECT_EQ(kv.at("g"), "null");
}

void expect_rejected(const std::string& json, const std::string& words) {
  try {
    params_from_json(json);
    ADD_FAILURE() << "accepted: " << json;
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(ParamsCodec, BadInputIsRejectedNamingTheKey) {
  expect_rejected(R"({"q": 2, "colour": "red"})", "unknown task parameter 'colour'");
  expect_rejected(R"({"q": "2"})", "task parameter q = \"2\" is not a number");
  expect_rejected(R"({"seed": -1})", "task parameter seed = -1 must be an integer in [0, ");
  expect_rejected(R"({"particles": 2.5})", "task parameter particles = 2.5 must be an integer");
  expect_rejected(R"({"dissipation_map": 2})", "dissipation_map = 2 must be an integer in [0, 1]");
  expect_rejected(R"({"path": "sphere"})", "path = 'sphere': allowed auto, rod");
  expect_rejected(R"({"target_quantity": 3})", "target_quantity = 3 is not a string");
  expect_rejected(R"({"q": 0.5})", "aspect ratio q");  // validate(): the physical range
  expect_rejected(R"({"snapshot_strain": -1})", "snapshot-strain");
  expect_rejected(R"({"q": 2,})", "not valid JSON");
  expect_rejected(R"([1, 2])", "must be a JSON object");
  EXPECT_THROW(parse_flat_json(R"({"a": {"b": 1}})"), std::runtime_error);
  EXPECT_THROW(parse_flat_json(R"({"a": 1, "a": 2})"), std::runtime_error);
  EXPECT_THROW(parse_flat_json(R"({"a": "open)"), std::runtime_error);
}

}  // namespace
}  // namespace rodflow::jobrunner
