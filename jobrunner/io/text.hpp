// Text of messages and tables: values shown safely and numbers in plain
// digits (used by every layer above; the command-line checks of cli/checks.hpp
// word their messages with them).
#pragma once

#include <string>

namespace rodflow::jobrunner {

// Printable form of a message or value: control bytes and NULs as \xNN, so
// a binary file's text never cuts or scrambles a message.
std::string printable(const std::string& s);

// A number as messages and tables print it (printf format f, default
// "%.6g": plain digits, no trailing zeros).
std::string number_text(double v, const char* f = "%.6g");

}  // namespace rodflow::jobrunner
