// One spelling per option and the did-you-mean of cli/spelling.hpp.
#include <gtest/gtest.h>

#include <memory>

#include "cli/spelling.hpp"

namespace rodflow::jobrunner {
namespace {

std::unique_ptr<CLI::App> make_app() {
  auto app = std::make_unique<CLI::App>("t");
  static int particles = 0;
  static double strain = 0;
  static std::string out;
  app->add_option("--particles", particles);
  app->add_option("--strain-equilibrate", strain);
  app->add_option("--out", out);
  return app;
}

TEST(Spelling, EditDistanceCountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(edit_distance("particles", "particles"), 0u);
  EXPECT_EQ(edit_distance("partciles", "particles"), 2u);  // a swap is two edits
  EXPECT_EQ(edit_distance("particle", "particles"), 1u);
  EXPECT_EQ(edit_distance("", "out"), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(Spelling, TheNearestOptionOfATypo) {
  const auto app_ptr = make_app();
  const CLI::App& app = *app_ptr;
  const auto near = nearest_options(app, "partciles");
  ASSERT_FALSE(near.empty());
  EXPECT_EQ(near.front(), "particles");
  EXPECT_EQ(nearest_options(app, "strain_equilibrat").front(), "strain-equilibrate");
  EXPECT_TRUE(nearest_options(app, "zzzzzzzzzz").empty());
}

TEST(Spelling, UnderscoresAreReadAsDashesOnlyForAnOption) {
  const auto app_ptr = make_app();
  const CLI::App& app = *app_ptr;
  EXPECT_EQ(dashed_spelling(app, "strain_equilibrate"), "strain-equilibrate");
  EXPECT_EQ(dashed_spelling(app, "strain-equilibrate"), "");  // already right
  EXPECT_EQ(dashed_spelling(app, "no_such"), "");
  const auto args =
      normalize_spelling({"--strain_equilibrate=3", "--particles", "5", "--", "--a_b"}, app, "run");
  const std::vector<std::string> want = {"--strain-equilibrate=3", "--particles", "5", "--",
                                         "--a_b"};
  EXPECT_EQ(args, want);
}

TEST(Spelling, AnUnknownOptionIsNamedWithItsNearestOption) {
  const auto app_ptr = make_app();
  const CLI::App& app = *app_ptr;
  const std::string msg = unknown_options_message(app, {"--partciles", "200"});
  EXPECT_NE(msg.find("unknown option '--partciles'; did you mean '--particles'?"),
            std::string::npos)
      << msg;
  EXPECT_EQ(unknown_options_message(app, {"200"}), "");  // not an option-like word
}

}  // namespace
}  // namespace rodflow::jobrunner
