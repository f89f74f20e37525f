// embedding_map.h: a picture of an embedding — its latents projected on their two principal
// components (embedding.h's pca_2d), one marker per shape, coloured by label, with a legend.
//
// Both axes have the same scale, so distances on the map are distances in the projection. Labels
// (sorted) take the tab10 colours (image.h's category_colour) as discs, then the same colours as
// squares, then as diamonds; test-split shapes are ringed in black. Drawn at twice the size and
// downsampled; text pixel-sharp after. The same embedding gives the same bytes.
#pragma once
#include <string>

#include "tools/embedding/embedding.h"
#include "tools/render/image.h"

namespace qloss {

// Inputs: e with at least 2 shapes; title drawn on top. Returns a 900 by 620 picture.
Image render_embedding_map(const Embedding& e, const std::string& title);

}  // namespace qloss
