// The vocabulary of output quantities: every quantity a run samples, once,
// with its unit, its meaning and what each layer does with it. Sampling
// (ShearRun::record_sample fills one value per entry, by index), the
// steady-state detection, the allowed target quantities, the HDF5 units,
// the result rows and SQL columns, the quasi-static fits, the results
// output and the Python scripts (through the database's `quantities` table)
// are all derived from this table. Adding a quantity is one entry here plus
// its computation in record_sample.
//
// The order is the order of the time series (and of checkpointed series):
// new entries go at the end, so that checkpoints of older builds still load.
// Units: mean diameter d, density rho, stiffness k (docs/physics.md#units); "1" is
// dimensionless. The stress sigma is tension-positive (a compressed packing
// has sigma_yy = -p_y).
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rodflow::observe {

// How a quantity is sampled.
enum class Sampling {
  Axis,     // the abscissa of the time series (shear strain): not averaged
  Average,  // every sample step; time average over the steady state with a block error
};
// Which runs define it.
enum class Applies {
  All,
  Rods,      // Q > 1 only (orientation): undefined for spheres, NULL in the results
  Friction,  // friction mu_p > 0 only: absent from a frictionless run's series, output and
             // results (NULL), which stay as they were before friction existed
};
// The quasi-static fit of `aggregate`: y(I) = y_c + a I^alpha.
enum class QuasiStaticFit {
  None,
  Alpha,   // with --alpha (0.4 in the paper)
  AlphaZ,  // with --alpha-z (0.5 in the paper, for Z)
};

struct QuantityInfo {
  std::string_view name;    // series column and estimate name
  std::string_view column;  // results column ("" = not in the results table; error in column_err)
  std::string_view unit;
  std::string_view symbol;  // a plot label (matplotlib mathtext, without $)
  std::string_view meaning;
  Sampling sampling = Sampling::Average;
  Applies applies = Applies::All;
  bool target = false;   // allowed as RunParams::target_quantity (automatic stopping)
  bool watched = false;  // the steady state waits until it has settled (MSER)
  QuasiStaticFit fit = QuasiStaticFit::None;
};

// clang-format off
inline constexpr std::array<QuantityInfo, 22> kQuantities = {{
    {"strain", "", "1", R"(\gamma)", "shear strain of the shear phase", Sampling::Axis},
    {"mu", "mu", "1", R"(\mu = \sigma_{xy}/p_y)", "sigma_xy / p_y (effective friction)",
     Sampling::Average, Applies::All, true, true, QuasiStaticFit::Alpha},
    {"n1", "n1", "1", R"(N_1/p_y)", "first normal-stress difference (sigma_xx - sigma_yy) / p_y",
     Sampling::Average, Applies::All, true, false, QuasiStaticFit::Alpha},
    {"n2", "n2", "1", R"(N_2/p_y)", "second normal-stress difference (sigma_yy - sigma_zz) / p_y",
     Sampling::Average, Applies::All, true, false, QuasiStaticFit::Alpha},
    {"phi", "phi", "1", R"(\phi)", "volume fraction (particle volume / box volume)",
     Sampling::Average, Applies::All, true, true, QuasiStaticFit::Alpha},
    {"z", "z", "1", R"(Z)", "contacts per particle, all particles (2 N_contacts / N)",
     Sampling::Average, Applies::All, true, true, QuasiStaticFit::AlphaZ},
    {"z_nr", "z_nr", "1", R"(Z_{nr})", "contacts per particle, particles with fewer than 2 contacts excluded"},
    {"p", "p", "k / d", R"(p)", "pressure -tr(sigma) / 3",
     Sampling::Average, Applies::All, true, true},
    {"sxx", "", "k / d", R"(\sigma_{xx})", "stress component sigma_xx (tension positive)"},
    {"syy", "", "k / d", R"(\sigma_{yy})", "stress component sigma_yy (tension positive)"},
    {"szz", "", "k / d", R"(\sigma_{zz})", "stress component sigma_zz (tension positive)"},
    {"sxy", "", "k / d", R"(\sigma_{xy})", "stress component sigma_xy"},
    {"syx", "", "k / d", R"(\sigma_{yx})", "stress component sigma_yx"},
    {"ly", "", "d", R"(L_y)", "box height L_y (gradient direction)"},
    {"theta_av", "theta_av", "degree", R"(\theta_{av})",
     "mean flow angle of the particle axes (directors: half the circular mean of 2 theta)",
     Sampling::Average, Applies::Rods, true, false},
    {"s", "s", "1", R"(S)", "nematic order parameter S (largest eigenvalue of the Q tensor)",
     Sampling::Average, Applies::Rods, true, true},
    {"ke", "", "k d^2", R"(E_k/N)", "kinetic energy per particle"},
    {"inertial", "inertial_measured", "1", R"(I)",
     "measured I = gamma_dot d / sqrt(-sigma_yy / rho)"},
    {"dissipation", "", "k d^2 / sqrt(rho d^3 / k)", R"(P_{diss})",
     "total dissipated power of the contacts: sum of b v_n^2 (normal dashpot), with friction "
     "plus the tangential dissipation (dissipation_t)"},
    {"sliding_fraction", "sliding_fraction", "1", R"(f_{slide})",
     "fraction of the contacts with F_n > 0 that slide (their tangential force at the Coulomb "
     "limit mu_p F_n this step)", Sampling::Average, Applies::Friction, true, false},
    {"mobilisation", "mobilisation", "1", R"(\langle F_t / \mu_p F_n \rangle)",
     "mean mobilisation of friction, the tangential force over its Coulomb limit mu_p F_n, over "
     "the contacts with F_n > 0", Sampling::Average, Applies::Friction, true, false},
    {"dissipation_t", "", "k d^2 / sqrt(rho d^3 / k)", R"(P_{diss,t})",
     "dissipated power of the tangential law: over contacts, the work of F_t on the sliding "
     "of the surfaces less the change of the spring energy (docs/physics.md#friction)",
     Sampling::Average, Applies::Friction},
}};
// clang-format on

// The index of a quantity by name, at compile time where the name is a
// literal (record_sample), or -1 when unknown.
constexpr int quantity_index(std::string_view name) noexcept {
  for (std::size_t k = 0; k < kQuantities.size(); ++k)
    if (kQuantities[k].name == name) return static_cast<int>(k);
  return -1;
}

// The entry of a name; nullptr when unknown.
constexpr const QuantityInfo* find_quantity(std::string_view name) noexcept {
  const int k = quantity_index(name);
  return k < 0 ? nullptr : &kQuantities[static_cast<std::size_t>(k)];
}

// The index of a name that must exist, at compile time: an unknown name
// does not compile.
consteval std::size_t qi(std::string_view name) {
  const int k = quantity_index(name);
  if (k < 0) throw std::invalid_argument("unknown quantity");
  return static_cast<std::size_t>(k);
}

// Whether the quantity is defined for a run of aspect ratio q and friction
// coefficient mu_p.
constexpr bool applies_to(const QuantityInfo& info, double q, double friction) noexcept {
  switch (info.applies) {
    case Applies::All:
      return true;
    case Applies::Rods:
      return q > 1.0;
    case Applies::Friction:
      return friction > 0.0;
  }
  return false;
}

// Whether a run's time series (and so its output and estimates) holds the
// quantity: all of them but the frictional ones of a frictionless run
// (rods-only quantities are recorded, as 0, for spheres too, as they always
// were).
constexpr bool recorded_for(const QuantityInfo& info, double friction) noexcept {
  return info.applies != Applies::Friction || friction > 0.0;
}

// Whether automatic stopping may target it; whether aggregate fits it.
constexpr bool is_target(const QuantityInfo& q) noexcept { return q.target; }
constexpr bool is_fitted(const QuantityInfo& q) noexcept { return q.fit != QuasiStaticFit::None; }

// The names of the entries that pass `keep`, joined by ", " (for messages
// and help texts), e.g. joined_names(is_target).
template <class Keep>
std::string joined_names(Keep keep) {
  std::string out;
  for (const auto& q : kQuantities) {
    if (!keep(q)) continue;
    if (!out.empty()) out += ", ";
    out += q.name;
  }
  return out;
}

}  // namespace rodflow::observe
