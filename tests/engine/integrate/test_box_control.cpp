// The box control in y (integrate/box_control.hpp): the feedback law's two
// gains, its clamp, the imposed rate of volume control, the drift's scale
// factor, and the state's checkpoint key.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "integrate/box_control.hpp"

namespace rodflow::integrate {
namespace {

BoxFeedback law(double gain) {
  BoxFeedback f;
  f.target_pressure = 1e-3;
  f.controller_time = 100.0;
  f.controller_gain = gain;
  f.max_box_rate = 1e-3;
  f.stiffness = 2.0;
  f.gamma_dot = 1e-2;
  return f;
}

TEST(BoxControl, ElasticLoopWithoutStrainGain) {
  // g = 1 / (k controller_time) = 1 / 200; an excess of 0.05 p_y.
  const BoxFeedback f = law(0.0);
  EXPECT_NEAR(feedback_rate(1.05e-3, f), 0.05e-3 / 200.0, 1e-12 * 0.05e-3 / 200.0);
  EXPECT_NEAR(feedback_rate(0.95e-3, f), -0.05e-3 / 200.0, 1e-12 * 0.05e-3 / 200.0);
  EXPECT_EQ(feedback_rate(1e-3, f), 0.0);
}

TEST(BoxControl, StrainGainWinsWhereItIsLarger) {
  // gain gamma_dot / p_y = 0.5 * 1e-2 / 1e-3 = 5, above 1 / 200.
  const BoxFeedback f = law(0.5);
  EXPECT_DOUBLE_EQ(feedback_rate(1.0001e-3, f), (1.0001e-3 - 1e-3) * (0.5 * 1e-2 / 1e-3));
}

TEST(BoxControl, RateIsClampedToTheMaximum) {
  const BoxFeedback f = law(0.5);
  EXPECT_EQ(feedback_rate(1.0, f), f.max_box_rate);
  EXPECT_EQ(feedback_rate(-1.0, f), -f.max_box_rate);
}

TEST(BoxControl, VolumeControlTakesTheImposedRate) {
  BoxControl c;
  c.update(ShearControl::Volume, 5.0, law(0.5), 2e-4);
  EXPECT_EQ(c.rate(), 2e-4);
  c.update(ShearControl::Stress, 1.05e-3, law(0.0), 2e-4);
  EXPECT_EQ(c.rate(), feedback_rate(1.05e-3, law(0.0)));
  EXPECT_EQ(c.scale(0.1), 1.0 + c.rate() * 0.1);
}

struct MapArchive {
  std::map<std::string, double> values;
  bool load = false;
  bool loading() const { return load; }
  void io(const std::string& name, double& v) {
    if (load)
      v = values.at(name);
    else
      values[name] = v;
  }
};

TEST(BoxControl, CheckpointRestoresTheRate) {
  BoxControl c;
  c.set_rate(-3e-4);
  MapArchive ar;
  c.checkpoint(ar);
  ASSERT_EQ(ar.values.count("control/box_rate"), 1u);
  BoxControl restored;
  ar.load = true;
  restored.checkpoint(ar);
  EXPECT_EQ(restored.rate(), -3e-4);
}

}  // namespace
}  // namespace rodflow::integrate
