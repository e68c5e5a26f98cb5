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

// A number for people: the shortest text that reads back to the same
// double (std::to_chars), e.g. 0.1, not 0.10000000000000001. Not for the
// canonical JSON of parameters (io/params_codec.hpp: 17 digits, which the
// task hashes are made of).
std::string shortest_number(double v);

}  // namespace rodflow::jobrunner
