#include "scenes/gltf_animation.h"

#include <glm/glm.hpp>

namespace skinray::gltf {

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

// A `weights` sampler's output: weight_count weights per entry (entries as for the other paths),
// float or normalized integers (glTF 2.0), finite.
template <typename Fail>
void read_weights(const tinygltf::Model& model, AccessorReader& reader, int output,
                  const std::string& channel_label, std::size_t per_key, const Fail& fail,
                  AnimationChannel* channel) {
  const std::string what = channel_label + " output";
  const auto values =
      reader.read(output, what, {TINYGLTF_TYPE_SCALAR},
                  {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
  const tinygltf::Accessor& accessor = model.accessors[output];
  if (accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !accessor.normalized)
    fail(what + " (accessor " + std::to_string(output) + "): integer weights must be normalized");
  const std::size_t expected = saturating_multiply(channel->times.size() * per_key,
                                                   static_cast<std::size_t>(channel->weight_count));
  if (values.count != expected)
    fail(what + ": " + std::to_string(values.count) + " weights for " +
         std::to_string(channel->times.size()) + " keys of " +
         std::to_string(channel->weight_count) + " morph targets (" +
         (per_key == 3 ? "3 per key and target for CUBICSPLINE" : "one per key and target") + ", " +
         std::to_string(expected) + ")");
  channel->weights.assign(values.values.begin(), values.values.end());
}

}  // namespace

void read_animations(const tinygltf::Model& model, AccessorReader& reader, const std::string& file,
                     Character* character) {
  auto fail = [&file](const std::string& what) { throw InputError(file + ": " + what); };
  std::vector<std::string> skipped;  // weights channels on nodes without morph targets
  for (std::size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& in = model.animations[a];
    const std::string label =
        "animation " + std::to_string(a) + (in.name.empty() ? "" : " '" + in.name + "'");
    Animation out;
    out.name = in.name;
    for (std::size_t c = 0; c < in.channels.size(); ++c) {
      const tinygltf::AnimationChannel& channel = in.channels[c];
      const std::string channel_label = label + " channel " + std::to_string(c);
      if (channel.target_node < 0) continue;  // targets something an extension defines
      if (channel.target_node >= static_cast<int>(character->nodes.size()))
        fail(channel_label + ": node " + std::to_string(channel.target_node) + " does not exist");
      AnimationChannel out_channel;
      out_channel.node = channel.target_node;
      if (channel.target_path == "translation")
        out_channel.path = AnimatedPath::kTranslation;
      else if (channel.target_path == "rotation")
        out_channel.path = AnimatedPath::kRotation;
      else if (channel.target_path == "scale")
        out_channel.path = AnimatedPath::kScale;
      else if (channel.target_path == "weights")
        out_channel.path = AnimatedPath::kWeights;
      else
        fail(channel_label + ": unknown path '" + channel.target_path + "'");
      const bool weights = out_channel.path == AnimatedPath::kWeights;
      // A weights channel of a node whose mesh has no morph targets animates nothing: skipped,
      // as three.js does (it binds the track to no influences), with the rest of the clip.
      out_channel.weight_count =
          weights ? static_cast<int>(character->nodes[channel.target_node].morph_weights.size())
                  : 0;
      if (weights && out_channel.weight_count == 0) {
        skipped.push_back(channel_label + " (node " + std::to_string(channel.target_node) + ")");
        continue;
      }
      if (channel.sampler < 0 || channel.sampler >= static_cast<int>(in.samplers.size()))
        fail(channel_label + ": sampler " + std::to_string(channel.sampler) + " does not exist");
      const tinygltf::AnimationSampler& sampler = in.samplers[channel.sampler];
      if (sampler.interpolation == "LINEAR" || sampler.interpolation.empty())
        out_channel.interpolation = Interpolation::kLinear;
      else if (sampler.interpolation == "STEP")
        out_channel.interpolation = Interpolation::kStep;
      else if (sampler.interpolation == "CUBICSPLINE")
        out_channel.interpolation = Interpolation::kCubicSpline;
      else
        fail(channel_label + ": unknown interpolation '" + sampler.interpolation + "'");
      const auto times = reader.read(sampler.input, channel_label + " input",
                                     {TINYGLTF_TYPE_SCALAR}, {TINYGLTF_COMPONENT_TYPE_FLOAT});
      if (times.count == 0) fail(channel_label + ": no keyframes");
      out_channel.times.resize(times.count);
      for (std::size_t k = 0; k < times.count; ++k) {
        out_channel.times[k] = static_cast<float>(times.values[k]);
        if (k > 0 && !(out_channel.times[k] > out_channel.times[k - 1]))
          fail(channel_label + " input: key times are not strictly increasing at key " +
               std::to_string(k));
      }
      const std::size_t per_key = out_channel.interpolation == Interpolation::kCubicSpline ? 3 : 1;
      if (weights) {
        read_weights(model, reader, sampler.output, channel_label, per_key, fail, &out_channel);
        out.channels.push_back(std::move(out_channel));
        continue;
      }
      const bool rotation = out_channel.path == AnimatedPath::kRotation;
      const auto values = reader.read(sampler.output, channel_label + " output",
                                      {rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3});
      if (values.count != times.count * per_key)
        fail(channel_label + " output: " + std::to_string(values.count) + " values for " +
             std::to_string(times.count) + " keys" +
             (per_key == 3 ? " (CUBICSPLINE needs 3 per key)" : ""));
      out_channel.values.resize(values.count);
      for (std::size_t k = 0; k < values.count; ++k) {
        glm::dvec4 value(values.at(k, 0), values.at(k, 1), values.at(k, 2),
                         rotation ? values.at(k, 3) : 0.0);
        // Rotation keys must be unit quaternions, but files round them (SimpleSkin stores
        // 0.383, 0.924): normalize, so that slerp sees the rotation the file means.
        // CUBICSPLINE tangents (entries 0 and 2 of each key) are not quaternions.
        const bool is_key_value = per_key == 1 || k % 3 == 1;
        if (rotation && is_key_value) {
          const double length = glm::length(value);
          if (length < 1e-6)
            fail(channel_label + " output: rotation key " + std::to_string(k / per_key) +
                 " is a zero quaternion");
          value /= length;
        }
        out_channel.values[k] = glm::vec4(value);
      }
      out.channels.push_back(std::move(out_channel));
    }
    character->animations.push_back(std::move(out));
  }
  if (!skipped.empty())
    character->notes.push_back(
        std::string(kWarningPrefix) +
        "weights channels of nodes without morph targets skipped: " + join(skipped));
}

}  // namespace skinray::gltf
