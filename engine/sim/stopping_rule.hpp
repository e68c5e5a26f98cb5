// When the shear phase of a run stops. The paper's protocol: a fixed strain
// (strain_equilibrate + strain_average). Automatic (RunParams::target_error
// > 0): every check_every samples the time series are examined; the
// transient ends where the slowest watched quantity has settled (MSER,
// observe/steady_state.hpp), and averaging stops when the block-averaged
// error of target_quantity is below target_error over at least
// strain_average of accumulated samples, or at strain_max (StopReason).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/run_parameters.hpp"
#include "system/archive.hpp"

namespace rodflow {

// How the shear phase ended. FixedStrain: the paper's protocol
// (strain_equilibrate, then strain_average). The others need target_error > 0:
// the steady state was detected from the time series and averaging stopped
// when the error of target_quantity fell below target_error (TargetError),
// or strain_max was reached first, in the steady state (MaxStrain) or
// without ever detecting one (MaxStrainNotSteady: averages over the second
// half, not to be trusted).
enum class StopReason { FixedStrain, TargetError, MaxStrain, MaxStrainNotSteady };
const char* stop_reason_name(StopReason r) noexcept;

// Time series of the sampled quantities, one column per name (column 0:
// the strain).
struct TimeSeries {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  const std::vector<double>& column(const std::string& name) const;
};

class StoppingRule {
 public:
  // Checks every strain 0.5 of samples (>= 20 samples).
  StoppingRule() = default;
  explicit StoppingRule(const RunParams& params);

  // With a target error: strain_max until the steady state is found, then
  // an estimate from the error so far (error ~ 1/sqrt(strain)).
  double total_strain(const RunParams& params, const TimeSeries& series) const noexcept;
  // Whether a sample (samples: the series' length after it) is one where
  // the series are examined.
  bool check_due(std::size_t samples) const noexcept { return samples % check_every_ == 0; }

  struct Decision {
    bool done = false;               // the shear phase ends
    bool reset_accumulated = false;  // the accumulations (histograms, profile, map) restart
  };
  // Examines the series at shear strain `strain`.
  Decision check(const RunParams& params, const TimeSeries& series, double strain);

  // The first steady sample (0 in the fixed protocol); where the
  // accumulations begin; the shear strain they span (0 before the first
  // sample after a restart).
  std::uint64_t steady_index() const noexcept { return steady_index_; }
  std::uint64_t accumulated_from() const noexcept { return accumulated_from_; }
  double strain_accumulated(const TimeSeries& series) const {
    const auto& strain = series.columns[0];
    return accumulated_from_ < strain.size() ? strain.back() - strain[accumulated_from_] : 0.0;
  }
  StopReason reason() const noexcept { return stop_reason_; }

  // (A checkpoint of version 1 has none of these: the fixed protocol, whose
  // defaults they are.)
  template <class Archive>
  void checkpoint(Archive& ar) {
    ar.io("run/check_every", check_every_);
    ar.io("run/steady_index", steady_index_);
    ar.io("run/accumulated_from", accumulated_from_);
    ar.io("run/steady_found", steady_found_);
    ar.io("run/last_error", last_error_);
    io_enum(ar, "run/stop_reason", stop_reason_);
  }

 private:
  // Samples before steady_index_ are the transient; the accumulations hold
  // samples from accumulated_from_ on (>= steady_index_ once steady).
  std::uint64_t check_every_ = 50, steady_index_ = 0, accumulated_from_ = 0;
  int steady_found_ = 0;
  double last_error_ = 0.0;
  StopReason stop_reason_ = StopReason::FixedStrain;
};

}  // namespace rodflow
