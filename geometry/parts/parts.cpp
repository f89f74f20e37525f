// parts.cpp: the kind table, recipes and their one-line text form.
#include "geometry/parts/parts.h"

#include <algorithm>
#include <charconv>
#include <sstream>

#include "core/error.h"
#include "core/rng.h"
#include "geometry/parts/parts_kinds.h"

namespace qloss {

namespace {

struct Kind {
  const char* name;
  void (*make)(Rng& rng, int vertices, MatrixX3d& V, MatrixX3i& F);
};

// Extruded kinds, then turned kinds, then the box: default_part_recipes cycles in this order.
constexpr Kind kKinds[] = {
    {"plate", plate_part},
    {"l_bracket", l_bracket_part},
    {"t_bracket", t_bracket_part},
    {"slotted_bar", slotted_bar_part},
    {"hex_nut", hex_nut_part},
    {"spur_gear", spur_gear_part},
    {"flange", flange_part},
    {"washer", washer_part},
    {"stepped_shaft", stepped_shaft_part},
    {"bushing", bushing_part},
    {"pulley", pulley_part},
    {"filleted_box", filleted_box_part},
};

constexpr int kMinVertices = 500;

// The value of "key=value" when the token has that key.
bool value_of(const std::string& token, const std::string& key, std::string& value) {
  if (token.compare(0, key.size() + 1, key + "=") != 0) return false;
  value = token.substr(key.size() + 1);
  return true;
}

template <class Int>
Int parse_int(const std::string& text, const std::string& token) {
  Int value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  QLOSS_CHECK(error == std::errc() && end == text.data() + text.size() && !text.empty(),
              "part recipe: expected an integer in '", token, "'");
  return value;
}

}  // namespace

const std::vector<std::string>& part_kinds() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Kind& k : kKinds) n.emplace_back(k.name);
    return n;
  }();
  return names;
}

void make_part(const PartRecipe& recipe, MatrixX3d& V, MatrixX3i& F) {
  QLOSS_CHECK(recipe.vertices >= kMinVertices, "make_part: expected at least ", kMinVertices,
              " vertices, found ", recipe.vertices);
  for (const Kind& k : kKinds)
    if (recipe.kind == k.name) {
      Rng rng(recipe.seed, 0);
      k.make(rng, recipe.vertices, V, F);
      return;
    }
  std::string known;
  for (const std::string& name : part_kinds()) known += (known.empty() ? "" : ", ") + name;
  fail("make_part: unknown part kind '", recipe.kind, "' (expected one of ", known, ")");
}

std::vector<PartRecipe> default_part_recipes(int count, uint64_t seed) {
  QLOSS_CHECK(count >= 0, "default_part_recipes: expected a count >= 0, found ", count);
  Rng rng(seed, 0);
  std::vector<PartRecipe> recipes;
  const std::vector<std::string>& kinds = part_kinds();
  for (int i = 0; i < count; ++i) {
    const uint64_t hi = rng.next_u32(), lo = rng.next_u32();
    recipes.push_back({kinds[size_t(i) % kinds.size()], (hi << 32) | lo});
  }
  return recipes;
}

std::string part_recipe_line(const PartRecipe& recipe) {
  std::ostringstream s;
  s << "kind=" << recipe.kind << " seed=" << recipe.seed << " vertices=" << recipe.vertices;
  return s.str();
}

PartRecipe parse_part_recipe(const std::string& line) {
  PartRecipe recipe;
  bool has_kind = false, has_seed = false;
  std::istringstream tokens(line);
  for (std::string token, value; tokens >> token;) {
    if (value_of(token, "kind", value)) {
      recipe.kind = value, has_kind = true;
    } else if (value_of(token, "seed", value)) {
      recipe.seed = parse_int<uint64_t>(value, token), has_seed = true;
    } else if (value_of(token, "vertices", value)) {
      recipe.vertices = parse_int<int>(value, token);
    } else {
      fail("part recipe: unexpected token '", token, "' in '", line, "' (expected kind=, seed=, vertices=)");
    }
  }
  QLOSS_CHECK(has_kind && has_seed, "part recipe: expected at least kind= and seed= in '", line, "'");
  const std::vector<std::string>& kinds = part_kinds();
  QLOSS_CHECK(std::find(kinds.begin(), kinds.end(), recipe.kind) != kinds.end(),
              "part recipe: unknown kind '", recipe.kind, "' in '", line, "'");
  return recipe;
}

}  // namespace qloss
