// The one error type for bad input (a file, a value, a parameter).
#pragma once

#include <stdexcept>

namespace skinray {

// The message names the source (a file, a part) and what is wrong; library code does not quote
// command-line flags (the command line adds them). The skinray command prints the message and
// exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace skinray
