// The text forms of a study's settings, shared by the command line's options and a `check`
// SPEC's keys: each parsed once here, with a message that names the option (or key) and the
// choices.
#pragma once

#include <string>
#include <vector>

#include "renderer/figures/close_up_focus.h"
#include "renderer/tracing/render_settings.h"
#include "skinning/normal_methods.h"
#include "skinning/posing.h"

namespace skinray {

// "640x480" -> (640, 480). Throws InputError naming the option for anything else.
void parse_size(const std::string& text, int& width, int& height);

// --error-max TEXT: "auto" or degrees in [0.1, 180]. Throws InputError for anything else.
void parse_error_max(const std::string& text, RenderSettings& settings);

// --normal-map-transform TEXT: "exact" or "tbn". Throws InputError for anything else.
NormalMapTransform parse_normal_map_transform(const std::string& text);

// Throws InputError for --mapped against the limit reference, which has no tangent frame and so
// no normal-mapped normal.
void check_mapped_errors(const RenderSettings& settings, NormalMethod reference);

// The methods a comparison shows besides exact: default_compared_methods(skinning) (LBS: the
// paper's eq2 and eq3; DQS: rotation), then each method in `added` (--methods: LBS blended,
// recomputed; DQS recomputed) that is not there yet. Throws InputError naming an unknown method
// or one of the other skinning model.
std::vector<NormalMethod> compared_methods(const std::vector<std::string>& added,
                                           SkinningModel skinning = SkinningModel::kLinearBlend);

// `text` of `option` (--focus): "auto", "none", or a joint of `prepared` by name. Throws
// InputError naming the option and listing the joints for an unknown name.
FocusRequest focus_request(const std::string& text, const PreparedCharacter& prepared,
                           const char* option);

}  // namespace skinray
