// font.h: a built-in 5 by 7 pixel bitmap font for titles, axis labels and numbers.
//
// The glyphs of printable ASCII (32 .. 126) are the classic 5x7 LCD font (as in HD44780-style
// character displays and Adafruit-GFX's glcdfont), stored one column per entry, bit 0 at the top;
// g, j, p, q and y are redrawn with real descenders (two rows below the baseline, rows 7 and 8),
// since squeezed above the baseline they read as capitals ("toP").
// Each character advances 6 pixels (5 and a gap) times `scale`. Bytes
// outside 32 .. 126 draw as '?', except UTF-8 continuation bytes, which draw nothing, so one
// non-ASCII character shows as one '?'.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "tools/render/image.h"

namespace qloss {

// Draws one line of text with its top-left corner at (x, y), each font pixel a scale by scale
// square. Clipped to the picture.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale = 1);
// The same, turned 90 degrees counter-clockwise (reading bottom to top, for a y-axis label), with
// the text's top-left corner, once turned, at (x, y + text_width): the text occupies the box from
// (x, y) of size text_height by text_width.
void draw_text_up(Image& image, int x, int y, std::string_view text, Rgb colour, int scale = 1);

// text itself when it is at most max_width pixels wide at scale, else "..." and as much of its end
// as fits (the end of a path or a name says most).
std::string elide(std::string_view text, int max_width, int scale = 1);

// text broken at spaces into lines of at most max_width pixels at scale; a word wider than that is
// cut into lines that fit, after its last '_' or '-' that fits when it has one, else between
// characters. No lines for empty text.
std::vector<std::string> wrap(std::string_view text, int max_width, int scale = 1);

int text_width(std::string_view text, int scale = 1);  // 6 * scale per character, less the last gap
int text_height(int scale = 1);                         // 9 * scale: capitals 7, descenders 2

}  // namespace qloss
