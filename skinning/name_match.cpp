#include "skinning/name_match.h"

#include <algorithm>
#include <cctype>
#include <limits>

#include "skinning/base/printable.h"

namespace skinray {

namespace {

// Optimal string alignment: Levenshtein's edits plus the swap of two neighbours ("foucs").
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1] ? 1 : 0)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// The edits closest_name allows for a word of `length` characters.
std::size_t allowed_edits(std::size_t length) {
  return std::clamp<std::size_t>(length / 3, 1, 3);
}

std::string folded(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool is_prefix_end(char c) {
  return c == ':' || c == '|' || c == '_';
}

// `longer` is a namespace prefix followed by `shorter` ("mixamorig:leftarm", "leftarm").
bool ends_after_prefix(std::string_view longer, std::string_view shorter) {
  return !shorter.empty() && longer.size() > shorter.size() && longer.ends_with(shorter) &&
         is_prefix_end(longer[longer.size() - shorter.size() - 1]);
}

// The name after its last ':' or '|' ("Armature|Walk" -> "Walk").
std::string_view without_namespace(std::string_view name) {
  const std::size_t cut = name.find_last_of(":|");
  return cut == std::string_view::npos ? name : name.substr(cut + 1);
}

// At most kListedNames of `names` (those of `which`), each as `listed` shows it or, without it,
// the name itself (quoted when `quote`), and how many more.
std::string name_list(std::span<const std::string> names, std::span<const std::size_t> which,
                      std::span<const std::string> listed, bool quote, std::string_view last) {
  const std::size_t shown = std::min(which.size(), kListedNames);
  std::string text;
  for (std::size_t i = 0; i < shown; ++i) {
    const std::size_t n = which[i];
    text += i == 0 ? "" : i + 1 == shown && shown == which.size() ? std::string(last) : ", ";
    const std::string name = printable(listed.empty() ? names[n] : listed[n]);
    text += quote ? "'" + name + "'" : name;
  }
  if (shown < which.size()) text += " and " + std::to_string(which.size() - shown) + " more";
  return text;
}

}  // namespace

std::string closest_name(const std::string& word, const std::vector<std::string>& candidates) {
  const std::size_t allowed = allowed_edits(word.size());
  std::string best;
  std::size_t best_distance = allowed + 1;
  for (const std::string& candidate : candidates) {
    const std::size_t d = edit_distance(word, candidate);
    if (d < best_distance) best = candidate, best_distance = d;
  }
  return best;
}

NameMatch match_name(std::string_view given, std::span<const std::string> names) {
  NameMatch match;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == given) return {true, {i}};
  const std::string g = folded(given);
  const std::string g_stem = folded(without_namespace(given));
  const auto by_rule = [&](auto&& meets) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (!names[i].empty() && meets(names[i])) match.names.push_back(i);
    return !match.names.empty();
  };
  if (by_rule([&](const std::string& name) { return folded(name) == g; })) return match;
  if (by_rule([&](const std::string& name) {
        const std::string n = folded(name), n_stem = folded(without_namespace(name));
        return ends_after_prefix(n, g) || ends_after_prefix(g, n) ||
               (!g_stem.empty() && n_stem == g_stem);
      }))
    return match;
  const std::size_t allowed = allowed_edits(given.size());
  std::size_t best = allowed + 1;
  std::vector<std::size_t> distance(names.size(), std::numeric_limits<std::size_t>::max());
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) continue;
    distance[i] = std::min(edit_distance(g, folded(names[i])),
                           edit_distance(g_stem, folded(without_namespace(names[i]))));
    best = std::min(best, distance[i]);
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    if (distance[i] == best && best <= allowed) match.names.push_back(i);
  return match;
}

std::string unmatched_name_message(std::string_view what, std::string_view given,
                                   std::span<const std::string> names, const NameMatch& match,
                                   std::string_view more_hint,
                                   std::span<const std::string> listed) {
  std::string message = "no " + std::string(what) + " '" + printable(given) + "'";
  if (!match.names.empty())
    return message + "; did you mean " + name_list(names, match.names, {}, true, " or ") + "?";
  if (names.empty()) return message + "; there are no " + std::string(what) + "s";
  std::vector<std::size_t> every(names.size());
  for (std::size_t i = 0; i < every.size(); ++i) every[i] = i;
  message +=
      "; the " + std::string(what) + "s are: " + name_list(names, every, listed, false, ", ");
  if (names.size() > kListedNames && !more_hint.empty())
    message += " (" + std::string(more_hint) + ")";
  return message;
}

}  // namespace skinray
