// One spelling per option, and help for a typo. An option is spelled with
// dashes (--strain-equilibrate) on the command line and in TOML files; the
// JSON key of the same parameter has underscores (strain_equilibrate, the
// task hash's form). The other spelling is accepted with a note on stderr,
// and an unknown option gets the nearest of the command's own options.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace rodflow::jobrunner {

// The long option names of a command (without dashes, first name of each
// option, --help included).
std::vector<std::string> long_option_names(const CLI::App& app);

// The option name ("strain-equilibrate") that a word spelled with
// underscores ("strain_equilibrate") means, or "" if none: only when the
// word itself is no option of app.
std::string dashed_spelling(const CLI::App& app, std::string_view name);

// Rewrites every "--a_b" (or "--a_b=v") of args that names an option of
// app as "--a-b", and an option's older name (export-snapshot --output, now
// --input) as its name, writing a note to stderr for each; the rest unchanged.
std::vector<std::string> normalize_spelling(const std::vector<std::string>& args,
                                            const CLI::App& app, std::string_view command);

// Levenshtein distance, for suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The nearest option names of app to an unknown word ("partciles"), those
// within two edits (or a third of the word), best first; empty if none.
std::vector<std::string> nearest_options(const CLI::App& app, std::string_view word);

// "unknown option '--partciles'; did you mean '--particles'?" for the
// unparsed words of a command; "" when none of them is an option-like word.
std::string unknown_options_message(const CLI::App& app, const std::vector<std::string>& extras);

}  // namespace rodflow::jobrunner
