#include "skinning/animation.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace skinray {

namespace {

// The first and the last key time over all channels ({0, 0} when none).
std::pair<double, double> key_range(const Animation& animation) {
  bool any = false;
  double first = 0.0, last = 0.0;
  for (const AnimationChannel& channel : animation.channels) {
    if (channel.times.empty()) continue;
    const double front = channel.times.front(), back = channel.times.back();
    first = any ? std::min(first, front) : front;
    last = any ? std::max(last, back) : back;
    any = true;
  }
  return {first, last};
}

}  // namespace

double Animation::first_key_time() const {
  return key_range(*this).first;
}

double Animation::end_time() const {
  // glTF requires key times >= 0; a file with only negative ones still gets the range [0, 0].
  return std::max(0.0, key_range(*this).second);
}

namespace {

glm::dquat to_quat(glm::dvec4 xyzw) {
  return glm::dquat(xyzw.w, xyzw.x, xyzw.y, xyzw.z);
}
glm::dvec4 to_xyzw(glm::dquat q) {
  return glm::dvec4(q.x, q.y, q.z, q.w);
}

// Unit quaternion; a zero one (malformed data) becomes the identity rather than NaN.
glm::dvec4 normalized_rotation(glm::dvec4 xyzw) {
  const double length = glm::length(xyzw);
  return length > 0.0 ? xyzw / length : glm::dvec4(0.0, 0.0, 0.0, 1.0);
}

std::string describe(const AnimationChannel& channel) {
  return "animation channel (node " + std::to_string(channel.node) + ")";
}

}  // namespace

namespace {

// Where `time` falls among a channel's keys: entry `k` alone (before the first key, after the
// last, or a single key), or the interval [t_k, t_{k+1}) at fraction s.
struct KeyPosition {
  std::size_t k = 0;
  bool between = false;
  double s = 0.0, interval = 0.0;
};

KeyPosition locate_key(const std::vector<float>& times, double time) {
  const std::size_t keys = times.size();
  if (keys == 1 || time <= times.front()) return {0};
  if (time >= times.back()) return {keys - 1};
  const auto after = std::upper_bound(times.begin(), times.end(), time,
                                      [](double t, float key) { return t < double(key); });
  const std::size_t k = std::size_t(after - times.begin()) - 1;
  const double interval = double(times[k + 1]) - double(times[k]);
  const double s = interval > 0.0 ? std::clamp((time - times[k]) / interval, 0.0, 1.0) : 0.0;
  return {k, true, s, interval};
}

// The channel's value at `at` from its entries (entry(i): the i-th stored value, of any type
// with + and scalar *): STEP holds key k, LINEAR mixes (`mix`, so that rotations slerp),
// CUBICSPLINE is glTF 2.0 Appendix C's Hermite spline, its tangents per unit of the spline
// parameter s (hence * interval).
template <class Value, class Entry, class Mix>
Value interpolate(const AnimationChannel& channel, const KeyPosition& at, const Entry& entry,
                  const Mix& mix) {
  const bool cubic = channel.interpolation == Interpolation::kCubicSpline;
  auto value = [&](std::size_t k) { return entry(cubic ? 3 * k + 1 : k); };
  if (!at.between) return value(at.k);
  const std::size_t k = at.k;
  const double s = at.s;
  switch (channel.interpolation) {
    case Interpolation::kStep:
      return value(k);
    case Interpolation::kLinear:
      return mix(value(k), value(k + 1), s);
    case Interpolation::kCubicSpline: {
      const Value out_tangent0 = entry(3 * k + 2) * at.interval;
      const Value in_tangent1 = entry(3 * (k + 1)) * at.interval;
      const double s2 = s * s, s3 = s2 * s;
      return (2 * s3 - 3 * s2 + 1) * value(k) + (s3 - 2 * s2 + s) * out_tangent0 +
             (-2 * s3 + 3 * s2) * value(k + 1) + (s3 - s2) * in_tangent1;
    }
  }
  return value(k);
}

void check_keys(const AnimationChannel& channel, std::size_t entries, double time) {
  const std::size_t keys = channel.times.size();
  const bool cubic = channel.interpolation == Interpolation::kCubicSpline;
  if (keys == 0) throw InputError(describe(channel) + ": no keys");
  if (entries != keys * (cubic ? 3 : 1))
    throw InputError(describe(channel) + ": " + std::to_string(entries) + " values for " +
                     std::to_string(keys) + " keys");
  if (!std::isfinite(time)) throw InputError(describe(channel) + ": sample time is not finite");
}

// A sampled translation, rotation or scale into a node's local transform (weights: nothing).
void apply_channel(AnimatedPath path, const glm::dvec4& v, NodeTransform* transform) {
  switch (path) {
    case AnimatedPath::kTranslation:
      transform->translation = glm::dvec3(v);
      break;
    case AnimatedPath::kRotation:
      transform->rotation = to_quat(v);
      break;
    case AnimatedPath::kScale:
      transform->scale = glm::dvec3(v);
      break;
    case AnimatedPath::kWeights:
      break;
  }
}

}  // namespace

glm::dvec4 sample_channel(const AnimationChannel& channel, double time) {
  if (channel.path == AnimatedPath::kWeights)
    throw InputError(describe(channel) + ": a weights channel is sampled by sample_weights");
  check_keys(channel, channel.values.size(), time);
  const bool rotation = channel.path == AnimatedPath::kRotation;
  const auto entry = [&](std::size_t i) { return glm::dvec4(channel.values[i]); };
  const auto mix = [&](const glm::dvec4& a, const glm::dvec4& b, double s) {
    if (!rotation) return glm::mix(a, b, s);
    // slerp (shortest path) needs unit keys; files store near-unit ones
    return to_xyzw(glm::slerp(to_quat(normalized_rotation(a)), to_quat(normalized_rotation(b)), s));
  };
  glm::dvec4 v = interpolate<glm::dvec4>(channel, locate_key(channel.times, time), entry, mix);
  if (rotation) return normalized_rotation(v);
  v.w = 0.0;
  return v;
}

std::vector<float> sample_weights(const AnimationChannel& channel, double time) {
  const std::size_t count = static_cast<std::size_t>(std::max(channel.weight_count, 0));
  if (channel.path != AnimatedPath::kWeights || count == 0)
    throw InputError(describe(channel) + ": not a weights channel");
  if (channel.weights.size() % count != 0)
    throw InputError(describe(channel) + ": " + std::to_string(channel.weights.size()) +
                     " weights are not a multiple of " + std::to_string(count) + " targets");
  check_keys(channel, channel.weights.size() / count, time);
  const KeyPosition at = locate_key(channel.times, time);
  std::vector<float> out(count);
  const auto mix = [](double a, double b, double s) { return a + (b - a) * s; };
  for (std::size_t w = 0; w < count; ++w) {
    const auto entry = [&](std::size_t i) { return double(channel.weights[i * count + w]); };
    out[w] = static_cast<float>(interpolate<double>(channel, at, entry, mix));
  }
  return out;
}

std::vector<std::vector<float>> sample_morph_weights(const Character& character, int animation,
                                                     double time) {
  std::vector<std::vector<float>> weights;
  weights.reserve(character.nodes.size());
  for (const Node& node : character.nodes) weights.push_back(node.morph_weights);
  if (animation >= 0 && animation < int(character.animations.size()))
    for (const AnimationChannel& channel : character.animations[animation].channels) {
      if (channel.path != AnimatedPath::kWeights) continue;
      if (channel.node < 0 || channel.node >= int(weights.size()) ||
          std::size_t(std::max(channel.weight_count, 0)) != weights[channel.node].size())
        throw InputError(character.source + ": animation '" + character.animations[animation].name +
                         "' animates " + std::to_string(channel.weight_count) +
                         " weights of node " + std::to_string(channel.node) +
                         ", which does not have as many targets");
      weights[channel.node] = sample_weights(channel, time);
    }
  for (std::size_t n = 0; n < weights.size(); ++n) {
    const std::vector<float>& overrides = character.nodes[n].morph_weight_overrides;
    for (std::size_t k = 0; k < overrides.size() && k < weights[n].size(); ++k)
      if (!std::isnan(overrides[k])) weights[n][k] = overrides[k];
  }
  return weights;
}

std::vector<NodeTransform> sample_local_transforms(const Character& character, int animation,
                                                   double time) {
  std::vector<NodeTransform> local;
  local.reserve(character.nodes.size());
  for (const Node& node : character.nodes) local.push_back(node.rest);
  if (animation < 0) return local;
  if (animation >= int(character.animations.size()))
    throw InputError(character.source + ": animation " + std::to_string(animation) +
                     " does not exist (it has " + std::to_string(character.animations.size()) +
                     ")");
  for (const AnimationChannel& channel : character.animations[animation].channels) {
    if (channel.node < 0 || channel.node >= int(local.size()))
      throw InputError(character.source + ": animation '" + character.animations[animation].name +
                       "' targets node " + std::to_string(channel.node) + " of " +
                       std::to_string(local.size()));
    NodeTransform& transform = local[channel.node];
    // glTF: a node with a matrix is not a valid animation target; its matrix stands.
    if (transform.matrix || channel.path == AnimatedPath::kWeights) continue;
    apply_channel(channel.path, sample_channel(channel, time), &transform);
  }
  return local;
}

glm::dmat4 local_matrix(const NodeTransform& transform) {
  if (transform.matrix) return *transform.matrix;
  const glm::dvec4 q = normalized_rotation(to_xyzw(transform.rotation));
  glm::dmat4 m = glm::mat4_cast(to_quat(q));  // T * R * S, glTF order
  m[0] *= transform.scale.x;
  m[1] *= transform.scale.y;
  m[2] *= transform.scale.z;
  m[3] = glm::dvec4(transform.translation, 1.0);
  return m;
}

std::vector<glm::dmat4> world_matrices(const Character& character,
                                       const std::vector<NodeTransform>& local) {
  const std::size_t count = character.nodes.size();
  if (local.size() != count)
    throw InputError(character.source + ": " + std::to_string(local.size()) +
                     " local transforms for " + std::to_string(count) + " nodes");
  enum : unsigned char { kUnvisited, kOnPath, kDone };
  std::vector<unsigned char> state(count, kUnvisited);
  std::vector<glm::dmat4> world(count, glm::dmat4(1.0));
  std::vector<int> path;  // from a node up to its first resolved ancestor
  for (std::size_t start = 0; start < count; ++start) {
    for (int node = int(start); node >= 0 && state[node] != kDone;) {
      if (state[node] == kOnPath)
        throw InputError(character.source + ": node hierarchy has a cycle through node " +
                         std::to_string(node) + " '" + character.nodes[node].name + "'");
      state[node] = kOnPath;
      path.push_back(node);
      const int parent = character.nodes[node].parent;
      if (parent >= int(count) || parent < -1)
        throw InputError(character.source + ": node " + std::to_string(node) + " '" +
                         character.nodes[node].name + "' has parent " + std::to_string(parent) +
                         " of " + std::to_string(count) + " nodes");
      node = parent;
    }
    // Resolve from the top of the path down: each parent is done before its child.
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      const int parent = character.nodes[*it].parent;
      world[*it] =
          parent >= 0 ? world[parent] * local_matrix(local[*it]) : local_matrix(local[*it]);
      state[*it] = kDone;
    }
    path.clear();
  }
  return world;
}

namespace {

// Rotation angle (radians) of the rotation factor of a 3x3 matrix, by polar decomposition
// (Higham's iteration R <- (R + R^{-T}) / 2), so that scale and shear do not count as bending.
// A singular matrix counts as no rotation.
double rotation_angle(const glm::dmat3& m) {
  const double det = glm::determinant(m);
  const double norm = glm::length(m[0]) + glm::length(m[1]) + glm::length(m[2]);
  if (!std::isfinite(det) || std::abs(det) <= 1e-12 * norm * norm * norm) return 0.0;
  glm::dmat3 r = det < 0.0 ? -m : m;  // a mirrored bone: measure the proper rotation part
  for (int i = 0; i < 50; ++i) {
    const glm::dmat3 next = 0.5 * (r + glm::inverse(glm::transpose(r)));
    const glm::dmat3 diff = next - r;
    r = next;
    if (glm::length(diff[0]) + glm::length(diff[1]) + glm::length(diff[2]) < 1e-14) break;
  }
  const glm::dquat q = glm::quat_cast(r);
  return 2.0 * std::atan2(glm::length(glm::dvec3(q.x, q.y, q.z)), std::abs(q.w));
}

}  // namespace

// Bounds the work of most_bent_time: candidate times x nodes evaluated per time.
constexpr std::size_t kMostBentWorkBudget = std::size_t(1) << 20;

double most_bent_time(const Character& character, int animation, int samples) {
  if (animation < 0 || animation >= int(character.animations.size())) return 0.0;
  const Animation& anim = character.animations[animation];
  const double last = anim.end_time();  // the clip is [0, last]
  // Validates the channels and the hierarchy (cycles, parents) once, with the messages of a
  // single sample, and gives the world matrices of every node that no channel moves.
  sample_local_transforms(character, animation, 0.0);
  const std::vector<glm::dmat4> rest_world =
      world_matrices(character, sample_local_transforms(character, -1, 0.0));

  // Only skinned joints are measured, so only they and their ancestors matter; of those, a
  // node whose chain no channel animates keeps its rest world matrix at every time.
  const std::size_t count = character.nodes.size();
  std::vector<std::vector<std::size_t>> node_channels(count);
  for (std::size_t c = 0; c < anim.channels.size(); ++c)
    if (anim.channels[c].path != AnimatedPath::kWeights &&
        !character.nodes[anim.channels[c].node].rest.matrix)
      node_channels[anim.channels[c].node].push_back(c);
  std::vector<unsigned char> needed(count, 0);
  for (const Skin& skin : character.skins)
    for (int joint : skin.joints)
      for (int node = joint; node >= 0 && node < int(count) && !needed[node];
           node = character.nodes[node].parent)
        needed[node] = 1;
  // Parents before children, by walking up from each node to the first one already placed
  // (no recursion: depth is file-controlled); world_matrices above has ruled out cycles.
  enum : unsigned char { kUnknown, kStatic, kMoving };
  std::vector<unsigned char> motion(count, kUnknown);
  std::vector<int> moving;  // needed nodes that move, parents first
  std::vector<int> path;
  for (std::size_t start = 0; start < count; ++start) {
    if (!needed[start]) continue;
    for (int node = int(start); node >= 0 && motion[node] == kUnknown;
         node = character.nodes[node].parent)
      path.push_back(node);
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      const int parent = character.nodes[*it].parent;
      const bool moves = !node_channels[*it].empty() || (parent >= 0 && motion[parent] == kMoving);
      motion[*it] = moves ? kMoving : kStatic;
      if (moves) moving.push_back(*it);
    }
    path.clear();
  }

  // Angle of every (skin, joint) slot; static slots once, moving ones per time.
  struct Slot {
    int node;
    glm::dmat4 bind;
  };
  std::vector<Slot> slots;
  std::vector<double> angles;
  std::vector<std::size_t> moving_slots;
  for (const Skin& skin : character.skins)
    for (std::size_t j = 0; j < skin.joints.size(); ++j) {
      const int joint = skin.joints[j];
      if (joint < 0 || joint >= int(count)) continue;
      const glm::dmat4 bind = j < skin.inverse_bind.size() ? skin.inverse_bind[j] : glm::dmat4(1.0);
      // Bone matrices world(joint) * inverse_bind are relative to the bind (rest mesh) pose.
      angles.push_back(
          motion[joint] == kMoving ? 0.0 : rotation_angle(glm::dmat3(rest_world[joint] * bind)));
      if (motion[joint] == kMoving) moving_slots.push_back(slots.size());
      slots.push_back({joint, bind});
    }

  // Uniform samples plus key times (piecewise animations peak at keys), fewer of both when
  // one time costs much (many moving nodes).
  const std::size_t work_per_time = std::max<std::size_t>(1, moving.size() + moving_slots.size());
  const std::size_t max_times = std::max<std::size_t>(8, kMostBentWorkBudget / work_per_time);
  const std::size_t requested = std::size_t(std::max(samples, 2));
  const std::size_t uniform = std::clamp<std::size_t>(max_times / 17, 2, requested);
  const std::size_t key_budget = std::min(16 * requested, max_times - uniform);
  std::vector<double> times;
  for (std::size_t i = 0; i < uniform; ++i) times.push_back(last * double(i) / double(uniform - 1));
  std::vector<double> keys;
  for (const AnimationChannel& channel : anim.channels)
    for (float t : channel.times)
      if (t >= 0.0 && t <= last) keys.push_back(t);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  // Densely keyed (baked) animations are sampled finely enough by a bounded subset of keys.
  const std::size_t stride = std::max<std::size_t>(1, (keys.size() + key_budget - 1) / key_budget);
  for (std::size_t i = 0; i < keys.size(); i += stride) times.push_back(keys[i]);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());

  std::vector<glm::dmat4> world = rest_world;
  double best_time = 0.0, best_angle = -1.0;
  for (double t : times) {
    // The same arithmetic as world_matrices(sample_local_transforms(t)), for moving nodes only.
    for (int node : moving) {
      NodeTransform local = character.nodes[node].rest;
      for (std::size_t c : node_channels[node]) {
        apply_channel(anim.channels[c].path, sample_channel(anim.channels[c], t), &local);
      }
      const int parent = character.nodes[node].parent;
      world[node] = parent >= 0 ? world[parent] * local_matrix(local) : local_matrix(local);
    }
    for (std::size_t s : moving_slots)
      angles[s] = rotation_angle(glm::dmat3(world[slots[s].node] * slots[s].bind));
    // Summed in skin and joint order, as before, so that ties resolve the same way.
    double angle = 0.0;
    for (double a : angles) angle += a;
    if (angle > best_angle + 1e-12) best_angle = angle, best_time = t;
  }
  return best_time;
}

}  // namespace skinray
