// parts.h: procedural CAD-like mechanical parts, qloss's bundled default dataset.
//
// Each part is a kind (plate, bracket, flange, ...) and a seed; every dimension is drawn from
// Rng(seed), so a recipe gives bit-for-bit the same mesh on every run. The meshes are closed,
// manifold, outward-oriented, one component, with sharp creases (walls meeting caps at 90
// degrees) and curved faces (holes, fillets, surfaces of revolution), and finely tessellated:
// flat faces carry interior vertices, as a CAD model's tessellation would after remeshing, so
// that simplifying to a few thousand vertices (the paper's preprocessing) has real work to do.
//
// A recipe prints as one line of text, "kind=flange seed=1234 vertices=8000", the format of
// data/recipes.txt.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/mesh.h"

namespace qloss {

struct PartRecipe {
  std::string kind;     // one of part_kinds()
  uint64_t seed = 0;    // all dimensions are drawn from Rng(seed, 0)
  int vertices = 8000;  // about how many vertices the mesh gets (-10% to +60%, see parts_solids.h)
};

// The kinds make_part knows, in the order default_part_recipes cycles through them.
const std::vector<std::string>& part_kinds();

// Outputs: V #V by 3 positions (the part's own units, about 1 to 4 across), F #F by 3 triangles.
// Throws qloss::Error for an unknown kind or a vertex count below 500.
void make_part(const PartRecipe& recipe, MatrixX3d& V, MatrixX3i& F);

// `count` recipes cycling through part_kinds() (so every kind appears about equally), each with
// its own seed drawn from Rng(seed).
std::vector<PartRecipe> default_part_recipes(int count, uint64_t seed);

// The recipe as one line of text (no newline), and back; parse_part_recipe throws qloss::Error
// naming the offending token on malformed text.
std::string part_recipe_line(const PartRecipe& recipe);
PartRecipe parse_part_recipe(const std::string& line);

}  // namespace qloss
