// The command line as the user typed it, quoted so that it can be pasted back into a POSIX shell:
// what a report records of how it was made.
#pragma once

#include <string>
#include <string_view>

namespace skinray::cli {

// `word` as one shell word: unchanged when it holds only characters no shell treats specially
// (letters, digits and _ - . / = : , + @ %), else in single quotes, each ' written as '\''.
// The empty word is ''.
std::string shell_quoted(std::string_view word);

// argv[0] .. argv[argc - 1], each shell_quoted, joined by spaces.
std::string shell_command_line(int argc, const char* const* argv);

}  // namespace skinray::cli
