// The vocabulary of run parameters: every RunParams field once, with its
// key, unit, meaning, default (RunParams{}), allowed range and how it enters
// the task hash. The canonical JSON (and so the task hash), its parser, the
// range checks of validate(), the command-line and TOML options and
// `rodflow parameters` are derived from this table; adding a parameter is
// one RunParams field plus one entry here (and its use in the run).
//
// The order is the canonical JSON's key order, which fixes every task hash:
// existing entries never move or change their rule; a new one goes at the
// end with a rule that leaves the canonical form of older tasks unchanged
// (WhenPositive: written only when switched on), and a legacy_default where
// stored JSON without the key means something other than the default.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "contact/normal_contact.hpp"
#include "contact/tangential_contact.hpp"

namespace rodflow {

// A parameter outside its allowed range; the message names key, value, range.
class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Which contact/integration path to use.
enum class PathChoice {
  Auto,  // sphere path for Q = 1, rod path otherwise
  Rod,   // rod path even for Q = 1 (for checks of the sphere shortcut)
};

// Whether a run accumulates the dissipation map (costs nothing when off).
enum class DissipationMapMode { Off, On };

// Which mass the normal dashpot b is derived from
// (docs/physics.md#damping-and-collision-time).
enum class DampingMass {
  Mean,  // two mean particles (m_eff = m / 2): one b for every pair (the default)
  Pair,  // each pair's reduced mass m_i m_j / (m_i + m_j): every binary collision has e
};

struct RunParams {
  double q = 1.0;          // Q = l / 2R >= 1
  double inertial = 1e-2;  // I = gamma_dot d / sqrt(p_y / rho) > 0
  std::uint64_t seed = 1;
  std::size_t particles = 1000;
  double restitution = 0.5;  // e in (0, 1]
  double pressure = 1e-3;    // p_y, in k / d
  // > 0 switches to volume control at this volume fraction (L_y fixed);
  // gamma_dot is then still I sqrt(p_y) / d with p_y = `pressure`.
  double volume_fraction = 0.0;
  double strain_equilibrate = 25.0;
  double strain_average = 5.0;
  double dt_fraction = 0.01;     // dt = dt_fraction * t_c
  double polydispersity = 0.1;   // std / mean of the radius
  double skin = 0.3;             // Verlet skin, mean diameters
  double sample_strain = 0.01;   // strain between samples
  double controller_time = 2.0;  // L_y feedback time, in units of L_x sqrt(rho d / k)
  double controller_gain = 1.0;  // L_y feedback per unit strain (StepSettings)
  // Automatic stopping (0: off, the fixed protocol). With a target, the
  // steady state is detected (MSER) instead of assumed after
  // strain_equilibrate, averaging lasts at least strain_average and stops
  // when the error of target_quantity is <= target_error, or at a total shear
  // strain of strain_max.
  double target_error = 0.0;
  std::string target_quantity = "mu";
  double strain_max = 100.0;
  double overlap_limit = 0.5;  // blow-up guard, fraction of the smaller radius
  int theta_bins = 36;
  int profile_bins = 10;
  PathChoice path = PathChoice::Auto;
  DissipationMapMode dissipation_map = DissipationMapMode::Off;  // needs Q > 1
  int map_band_rings = 8;  // rings over half the cylindrical band
  int map_cap_rings = 8;   // rings over a cap, equator to pole
  // > 0: keep the configuration every snapshot_strain of shear strain
  // (Snapshots); 0: off, nothing stored or computed.
  double snapshot_strain = 0.0;
  // With automatic stopping: the averages never begin before this shear
  // strain of the run (0: where MSER puts the end of the transient). A fresh
  // packing of rods overshoots in mu while it aligns (Q = 2, I = 10^-2: mu
  // about 0.147 over strain 1-3 against 0.138 later), which MSER and the
  // drift check can miss in a short run.
  double strain_steady_min = 0.0;
  // Coulomb friction with a tangential spring (docs/physics.md#friction):
  // mu_p (0: frictionless, nothing of it computed), k_t / k and
  // x_gt = gamma_t / b. Frictional spheres take the rod path (they spin).
  double friction = 0.0;
  double tangential_stiffness = 2.0 / 7.0;
  double tangential_damping = 0.5;
  // The mass of the dashpot: the mean particles' (one b) or each pair's.
  DampingMass damping_mass = DampingMass::Mean;
};

// Checks every parameter against its entry of kParameters below, then what
// depends on more than one; throws ParameterError naming the first bad one.
void validate(const RunParams& p);

// Mean particle (radius 0.5) mass, and the contact law derived from it.
double reference_mass(double q);
contact::NormalContactParams contact_for(const RunParams& p);
// The tangential law of p (friction 0: off) on the normal law contact_for(p).
contact::TangentialContactParams friction_for(const RunParams& p);
// The pair damping of p (damping_mass = mean: off).
contact::PairDampingParams pair_damping_for(const RunParams& p);

// The box the parameters imply: the volume fraction that sets L_x = L_z
// under stress control, the cube side that holds the particles at it (or at
// volume_fraction), and the longest particle (largest radius).
inline constexpr double kPackingGuess = 0.6;
double box_side(const RunParams& p);
double longest_particle(const RunParams& p);

enum class ParamKind {
  Real,     // a finite double
  Integer,  // an integer (JSON integer; stored as the field's integer type)
  Choice,   // one of a few names (path, target_quantity): text in JSON
  Switch,   // a mode given as 0/1 in JSON and as a flag on the command line
};

// When a parameter is written into the canonical JSON (and so the hash).
enum class InHash {
  Always,
  WithTargetError,  // only with automatic stopping (target_error > 0)
  WhenPositive,     // only when its value is > 0 (off by default)
  WithFriction,     // only with friction (friction > 0)
  UnlessDefault,    // only when its value is not the default (RunParams{})
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

struct Bound {
  double value = 0.0;
  bool open = false;  // excluded
};

// (std::size_t is std::uint64_t on the platforms rodflow builds on.)
static_assert(std::is_same_v<std::size_t, std::uint64_t>);
using ParamMember =
    std::variant<std::monostate, double RunParams::*, int RunParams::*, std::uint64_t RunParams::*>;

// The Choice and Switch parameters through text, for the table below: the
// value ("auto", "rod"; a Switch "0" or "1"), setting it (false: a name not
// allowed), and the allowed names for messages.
std::string path_text(const RunParams& p);
bool set_path(RunParams& p, std::string_view v);
std::string path_choices();
std::string dissipation_map_text(const RunParams& p);
bool set_dissipation_map(RunParams& p, std::string_view v);
std::string switch_choices();
std::string target_quantity_text(const RunParams& p);
bool set_target_quantity(RunParams& p, std::string_view v);
std::string target_quantity_choices();
std::string damping_mass_text(const RunParams& p);
bool set_damping_mass(RunParams& p, std::string_view v);
std::string damping_mass_choices();

struct ParamInfo {
  std::string_view key;    // JSON and TOML key; command-line option --key with '_' -> '-'
  std::string_view label;  // how messages name it ("aspect ratio q")
  std::string_view unit;   // "1" is dimensionless; d, rho, k as in docs/physics.md#units
  std::string_view meaning;
  ParamKind kind;
  ParamMember member;       // the field (monostate for Choice and Switch)
  Bound lo{}, hi{};         // the allowed range (Real and Integer)
  std::string_view note{};  // added to the range in messages and help ("0: stress control")
  InHash hash = InHash::Always;
  // Value meant when the key is missing from stored JSON (tasks written
  // before the parameter existed); NaN: the default.
  double legacy_default = std::numeric_limits<double>::quiet_NaN();
  // Choice and Switch: the value as text and back, and the allowed names
  // (the functions above); flag: the command-line flag when it is not
  // --key (--rod-path).
  std::string (*get_text)(const RunParams&) = nullptr;
  bool (*set_text)(RunParams&, std::string_view) = nullptr;
  std::string (*choices)() = nullptr;
  std::string_view flag{};
};

// clang-format off
inline constexpr std::array<ParamInfo, 31> kParameters = {{
    {"q", "aspect ratio q", "1", "aspect ratio Q = l / 2R (1: spheres)", ParamKind::Real,
     &RunParams::q, {1.0}, {20.0}, "1 is a sphere"},
    {"inertial", "inertial number I", "1", "inertial number I = gamma_dot d / sqrt(p_y / rho)",
     ParamKind::Real, &RunParams::inertial, {0.0, true}, {1.0}},
    {"seed", "seed", "1", "random seed (radii, positions and orientations of the initial packing)", ParamKind::Integer,
     &RunParams::seed, {0.0}, {kInf}, "up to 2^63 - 1"},
    {"particles", "particles", "1", "number of particles", ParamKind::Integer,
     &RunParams::particles, {2.0}, {1e7}},
    {"restitution", "restitution e", "1", "normal restitution coefficient e", ParamKind::Real,
     &RunParams::restitution, {0.0, true}, {1.0}},
    {"pressure", "pressure p_y", "k / d", "imposed normal stress p_y", ParamKind::Real,
     &RunParams::pressure, {0.0, true}, {1.0}},
    {"volume_fraction", "volume fraction", "1",
     "volume control at this volume fraction (L_y fixed)", ParamKind::Real,
     &RunParams::volume_fraction, {0.0}, {0.9, true}, "0: stress control"},
    {"strain_equilibrate", "strain-equilibrate", "1", "shear strain before averaging (fixed protocol)",
     ParamKind::Real, &RunParams::strain_equilibrate, {0.0}, {kInf}},
    {"strain_average", "strain-average", "1",
     "shear strain of the averages (the least, with --target-error)", ParamKind::Real,
     &RunParams::strain_average, {0.0, true}, {kInf}},
    {"dt_fraction", "dt-fraction", "1", "time step as a fraction of the collision time t_c",
     ParamKind::Real, &RunParams::dt_fraction, {0.0, true}, {0.25},
     "beyond t_c/4 the integration is unstable; the paper uses 0.01"},
    {"polydispersity", "polydispersity", "1", "std / mean of the radius (uniform distribution)",
     ParamKind::Real, &RunParams::polydispersity, {0.0}, {0.5}},
    {"skin", "skin", "d", "Verlet skin", ParamKind::Real, &RunParams::skin, {0.0, true}, {2.0}},
    {"sample_strain", "sample-strain", "1", "shear strain between samples", ParamKind::Real,
     &RunParams::sample_strain, {0.0, true}, {kInf}, "and <= strain-average"},
    {"controller_time", "controller-time", "L_x sqrt(rho d / k)", "L_y feedback time",
     ParamKind::Real, &RunParams::controller_time, {0.0, true}, {kInf}},
    {"controller_gain", "controller-gain", "1",
     "L_y feedback per unit strain: a relative stress error of 1 changes ln L_y by this much per "
     "unit shear strain", ParamKind::Real, &RunParams::controller_gain, {0.0}, {10.0},
     "0: elastic loop only", InHash::Always, 0.0},
    {"overlap_limit", "overlap-limit", "1",
     "blow-up guard: largest overlap, fraction of the smaller radius", ParamKind::Real,
     &RunParams::overlap_limit, {0.0, true}, {1.0}},
    {"theta_bins", "theta-bins", "1", "bins of the orientation histogram", ParamKind::Integer,
     &RunParams::theta_bins, {1.0}, {3600.0}},
    {"profile_bins", "profile-bins", "1", "bins of the velocity profile", ParamKind::Integer,
     &RunParams::profile_bins, {1.0}, {1000.0}},
    {"path", "path", "1", "contact path: auto (sphere path for Q = 1) or rod (--rod-path)",
     ParamKind::Choice, std::monostate{}, {}, {}, "auto or rod", InHash::Always,
     std::numeric_limits<double>::quiet_NaN(), path_text, set_path, path_choices, "--rod-path"},
    {"dissipation_map", "dissipation-map", "1",
     "accumulate the dissipation map on the particle surface (Q > 1)", ParamKind::Switch,
     std::monostate{}, {0.0}, {1.0}, "0: off, 1: on", InHash::Always,
     std::numeric_limits<double>::quiet_NaN(), dissipation_map_text, set_dissipation_map,
     switch_choices},
    {"map_band_rings", "map-band-rings", "1", "dissipation map rings over half the band",
     ParamKind::Integer, &RunParams::map_band_rings, {1.0}, {1000.0}},
    {"map_cap_rings", "map-cap-rings", "1", "dissipation map rings over a cap",
     ParamKind::Integer, &RunParams::map_cap_rings, {1.0}, {1000.0}},
    {"target_error", "target-error", "(that of the target quantity)",
     "automatic stopping: detect the steady state, average until the error of --target-quantity "
     "is at most this", ParamKind::Real, &RunParams::target_error, {0.0}, {kInf},
     "0: fixed strains", InHash::WithTargetError},
    {"target_quantity", "target-quantity", "1", "quantity of --target-error",
     ParamKind::Choice, std::monostate{}, {}, {}, "", InHash::WithTargetError,
     std::numeric_limits<double>::quiet_NaN(), target_quantity_text, set_target_quantity,
     target_quantity_choices},
    {"strain_max", "strain-max", "1", "with --target-error: stop at this total shear strain in any case",
     ParamKind::Real, &RunParams::strain_max, {0.0}, {1e6}, "and >= strain-average",
     InHash::WithTargetError},
    {"snapshot_strain", "snapshot-strain", "1",
     "keep the configuration every this much shear strain in output.h5 (snapshots/; rodflow "
     "export-snapshot)", ParamKind::Real, &RunParams::snapshot_strain, {0.0}, {kInf},
     "0: none", InHash::WhenPositive},
    {"strain_steady_min", "strain-steady-min", "1",
     "with --target-error: the averages never begin before this shear strain of the run (a fresh "
     "packing's transient, e.g. the stress overshoot of rods while they align)", ParamKind::Real,
     &RunParams::strain_steady_min, {0.0}, {kInf},
     "0: where the steady-state detection puts it; and <= strain-max - strain-average - 100 "
     "sample-strain",
     InHash::WhenPositive},
    {"friction", "friction mu_p", "1",
     "interparticle Coulomb friction coefficient mu_p, with a tangential spring and dashpot "
     "(spheres then rotate)", ParamKind::Real, &RunParams::friction, {0.0}, {10.0},
     "0: frictionless", InHash::WhenPositive},
    {"tangential_stiffness", "tangential-stiffness", "1",
     "with --friction: stiffness of the tangential spring k_t / k", ParamKind::Real,
     &RunParams::tangential_stiffness, {0.0, true}, {10.0}, "", InHash::WithFriction},
    {"tangential_damping", "tangential-damping", "1",
     "with --friction: tangential dashpot x_gt = gamma_t / b (b the normal dashpot)",
     ParamKind::Real, &RunParams::tangential_damping, {0.0}, {10.0}, "", InHash::WithFriction},
    {"damping_mass", "damping-mass", "1",
     "mass of the normal dashpot b (and so of gamma_t): mean, from two mean particles (one b "
     "for every pair, e for their head-on collision), or pair, from each pair's reduced mass "
     "(every head-on binary collision has e)", ParamKind::Choice, std::monostate{}, {}, {},
     "mean or pair", InHash::UnlessDefault, std::numeric_limits<double>::quiet_NaN(),
     damping_mass_text, set_damping_mass, damping_mass_choices},
}};
// clang-format on

// The entry of a key; nullptr when unknown.
const ParamInfo* find_parameter(std::string_view key) noexcept;

// The command-line option of a parameter: "--" + key with '_' -> '-'.
std::string option_name(const ParamInfo& p);

// A Real or Integer parameter's value as a double.
double get_number(const RunParams& p, const ParamInfo& info);
// An Integer parameter's value, exact (a 64-bit seed does not pass through
// a double).
long long get_integer(const RunParams& p, const ParamInfo& info);
// Sets a Real or Integer parameter from a double (an integer value within
// the field's type; checked by the caller).
void set_number(RunParams& p, const ParamInfo& info, double value);

// A number as messages show it: 6 significant digits.
std::string short_number(double x);

// The allowed range as text, e.g. "(0, 1]" or ">= 0", with the note.
std::string range_text(const ParamInfo& info);

// Throws ParameterError naming label, value and range when a Real or
// Integer value is not finite or outside the entry's range.
void check_range(const ParamInfo& info, double value);

// Whether the entry is written into the canonical JSON of p.
bool in_canonical_json(const ParamInfo& info, const RunParams& p);

}  // namespace rodflow
