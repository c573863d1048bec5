// The help texts and messages of the command line that name normal methods, all made from the
// method table (skinning/normal_methods.h), so that adding a method changes them all.
#pragma once

#include <string>

namespace skinray::cli {

// skinray's own description: what it is, then every model's methods with their descriptions.
std::string app_description();

// "eq2 and eq3 (lbs) or rotation (dqs)": what a comparison shows against exact by default.
std::string compared_list();
// "blended, recomputed (lbs); recomputed (dqs)": what --methods may add to that.
std::string addable_list();
// "lbs blended, dqs rotation": the method engines use under each model.
std::string engine_methods_text();
// "lbs: exact, eq2, eq3, blended, recomputed; dqs: exact, rotation, recomputed": every model's
// methods, for texts that list them all.
std::string all_methods_text();
// "eq2; with --skinning dqs rotation": the first compared method of each model (what ranks
// joints by default).
std::string first_compared_text();

// compare's description: its panels in order, the close-up row, each model's still.
std::string compare_command_help();

}  // namespace skinray::cli
