// The one error type for bad input (a file, a value, a parameter).
#pragma once

#include <stdexcept>
#include <string>

namespace skinray {

// The message names the source (a file, a part) and what is wrong. Library code does not quote
// command-line flags: where a rule the user may relax refused the input, `rule()` says which,
// and the command line names its own option for it. The skinray command prints the message and
// exits with code 2.
class InputError : public std::runtime_error {
 public:
  enum class Rule {
    kNone,
    kModelFolder,  // a URI leaves the model's folder (GltfLoadOptions::allow_outside_uris)
    kInputBudget,  // decoded data over the limit (GltfLoadOptions::max_input_bytes)
  };
  explicit InputError(const std::string& what, Rule rule = Rule::kNone)
      : std::runtime_error(what), rule_(rule) {}
  Rule rule() const { return rule_; }

 private:
  Rule rule_;
};

}  // namespace skinray
