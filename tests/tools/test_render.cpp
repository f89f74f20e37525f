// test_render.cpp: pictures — the PNG writer checked by parsing and inflating its own output,
// the rasteriser's coverage and depth test, the font's box and line breaks, the comparison grid,
// the figure grid and the loss plot, and the errors a user can cause.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "core/error.h"
#include "core/rng.h"
#include "core/io/crc32.h"
#include "core/io/file_bytes.h"
#include "geometry/sharp_edges.h"
#include "tests/geometry/mesh_fixtures.h"
#include "tests/test_util.h"
#include "tools/render/comparison.h"
#include "tools/render/deflate.h"
#include "tools/render/figure_grid.h"
#include "tools/render/font.h"
#include "tools/render/loss_curves.h"
#include "tools/render/png.h"
#include "tools/render/render.h"
#include "tools/render/sharp_picture.h"

namespace qloss::test {

namespace fs = std::filesystem;

namespace {

uint32_t u32_be(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | uint8_t(s[at + i]);
  return v;
}

// An independent inflater (RFC 1951) for the two block types a simple writer may use: stored
// (BTYPE 00) and fixed Huffman (BTYPE 01). Anything else, or a malformed stream, throws (which
// fails the test case).
struct Inflater {
  const std::string& in;
  size_t bit = 0;  // next bit, LSB first within each byte

  static void need(bool ok, const char* what) {
    if (!ok) throw std::runtime_error(std::string("inflate: ") + what);
  }

  uint32_t bits(int n) {  // n bits as a number, first bit least significant
    uint32_t v = 0;
    for (int i = 0; i < n; ++i, ++bit) {
      need(bit / 8 < in.size(), "past the end");
      v |= uint32_t(uint8_t(in[bit / 8]) >> (bit % 8) & 1) << i;
    }
    return v;
  }
  uint32_t code(int n) {  // a Huffman code: first bit most significant
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) v = v << 1 | bits(1);
    return v;
  }
  int fixed_symbol() {  // 7-bit codes 0-23 are 256-279; 8-bit 48-191 are 0-143, 192-199 are 280-287; else 9 bits
    uint32_t c = code(7);
    if (c <= 23) return int(256 + c);
    c = c << 1 | bits(1);
    if (c >= 0x30 && c <= 0xBF) return int(c - 0x30);
    if (c >= 0xC0 && c <= 0xC7) return int(280 + c - 0xC0);
    c = c << 1 | bits(1);
    need(c >= 0x190, "not a fixed code");
    return int(144 + c - 0x190);
  }

  std::string run() {
    static const int len_base[] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                   31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static const int len_extra[] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                    2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    std::string out;
    for (bool last = false; !last;) {
      last = bits(1);
      const uint32_t type = bits(2);
      need(type <= 1, "a dynamic or reserved block");
      if (type == 0) {
        bit = (bit + 7) / 8 * 8;
        const uint32_t len = bits(16), nlen = bits(16);
        need(len == (~nlen & 0xFFFF), "NLEN is not the complement of LEN");
        need(bit / 8 + len <= in.size(), "a stored block past the end");
        out += in.substr(bit / 8, len);
        bit += 8 * size_t(len);
        continue;
      }
      for (;;) {
        const int s = fixed_symbol();
        if (s < 256) {
          out.push_back(char(s));
          continue;
        }
        if (s == 256) break;
        need(s <= 285, "length symbol 286 or 287");
        const int length = len_base[s - 257] + int(bits(len_extra[s - 257]));
        const int d = int(code(5));
        need(d <= 29, "distance code 30 or 31");
        const int extra = d < 4 ? 0 : d / 2 - 1;
        const int base = d < 4 ? d + 1 : ((2 + (d & 1)) << extra) + 1;
        const size_t distance = size_t(base) + bits(extra);
        need(distance <= out.size(), "a distance before the start");
        for (int k = 0; k < length; ++k) out.push_back(out[out.size() - distance]);
      }
    }
    return out;
  }
};

// A PNG file parsed the long way: every chunk's CRC checked, the IDAT zlib stream inflated and
// its Adler-32 checked.
struct ParsedPng {
  uint32_t width = 0, height = 0;
  std::string ihdr_rest;  // bit depth, colour type, compression, filter, interlace
  std::string raw;        // the inflated scanlines, filter bytes included
  std::vector<std::string> chunk_types;
};

ParsedPng parse_png(const std::string& file) {
  ParsedPng p;
  REQUIRE(file.size() >= 8);
  REQUIRE(file.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  std::string idat;
  for (size_t at = 8; at < file.size();) {
    REQUIRE(at + 12 <= file.size());
    const uint32_t len = u32_be(file, at);
    REQUIRE(at + 12 + len <= file.size());
    const std::string type = file.substr(at + 4, 4), data = file.substr(at + 8, len);
    CHECK(u32_be(file, at + 8 + len) == crc32_update(0, file.data() + at + 4, 4 + len));
    p.chunk_types.push_back(type);
    if (type == "IHDR") {
      REQUIRE(len == 13);
      p.width = u32_be(data, 0);
      p.height = u32_be(data, 4);
      p.ihdr_rest = data.substr(8);
    }
    if (type == "IDAT") idat += data;
    at += 12 + len;
  }
  REQUIRE(idat.size() >= 6);
  const int cmf = uint8_t(idat[0]), flg = uint8_t(idat[1]);
  CHECK((cmf & 0x0F) == 8);  // deflate
  CHECK((cmf * 256 + flg) % 31 == 0);
  const std::string body = idat.substr(2, idat.size() - 6);
  Inflater inflater{body};
  p.raw = inflater.run();
  CHECK((inflater.bit + 7) / 8 == body.size());  // nothing after the last block but padding
  CHECK(u32_be(idat, idat.size() - 4) == adler32_update(1, p.raw.data(), p.raw.size()));
  return p;
}

// A picture whose every byte differs from its neighbours, so misplaced bytes show.
Image gradient(int w, int h) {
  Image img(w, h);
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = uint8_t(i * 7 + i / 3);
  return img;
}

int non_white(const Image& img) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += img.at(x, y) != kWhite;
  return n;
}

// The cube [-0.5, 0.5]^3.
void centred_cube(MatrixX3d& V, MatrixX3i& F) {
  unit_cube(V, F);
  V.array() -= 0.5;
}

// The square [-h, h]^2 at height z in the x-y plane, as two triangles.
void square(double h, double z, MatrixX3d& V, MatrixX3i& F) {
  V.resize(4, 3);
  V << -h, -h, z, h, -h, z, h, h, z, -h, h, z;
  F.resize(2, 3);
  F << 0, 1, 2, 0, 2, 3;
}

std::string write_text(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("adler32 matches the RFC 1950 definition") {
  CHECK(adler32_update(1, "Wikipedia", 9) == 0x11E60398u);  // the worked example on Wikipedia
  CHECK(adler32_update(1, "", 0) == 1u);
  // Split input continues the sum; a long run exercises the deferred modulo.
  const std::string big(100000, '\xff');
  CHECK(adler32_update(adler32_update(1, big.data(), 40000), big.data() + 40000, 60000) ==
        adler32_update(1, big.data(), big.size()));
}

TEST_CASE("deflate_fixed round-trips: empty, random, runs, long repeats, far matches") {
  Rng rng(3, 0);
  std::string noise(70000, '\0'), runs, far;
  for (char& c : noise) c = char(rng.uniform() * 256.0);
  for (int i = 0; i < 300; ++i) runs += std::string(size_t(1 + i % 300), char('a' + i % 3));
  far = noise.substr(0, 20000) + std::string(15000, 'x') + noise.substr(0, 20000);  // matches 35000 back: too far
  for (const std::string& text : {std::string(), std::string("a"), std::string("abcabcabcabcabc"), noise, runs, far}) {
    const std::string packed = deflate_fixed(text);
    Inflater inflater{packed};
    CHECK(inflater.run() == text);
  }
  CHECK(deflate_fixed(std::string(100000, '\xff')).size() < 1000);  // runs cost bits, not bytes
}

TEST_CASE("a PNG parses: signature, IHDR, CRCs, zlib stream, Adler-32, rows") {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {7, 5}, {200, 150}}) {
    const Image img = gradient(w, h);
    const ParsedPng p = parse_png(encode_png(img));
    CHECK(p.chunk_types == std::vector<std::string>{"IHDR", "IDAT", "IEND"});
    CHECK(p.width == uint32_t(w));
    CHECK(p.height == uint32_t(h));
    CHECK(p.ihdr_rest == std::string("\x08\x02\x00\x00\x00", 5));
    REQUIRE(p.raw.size() == size_t(h) * (1 + 3 * size_t(w)));
    for (int y = 0; y < h; ++y) {
      const size_t row = size_t(y) * (1 + 3 * size_t(w));
      CHECK(p.raw[row] == '\0');
      CHECK(p.raw.compare(row + 1, 3 * size_t(w), reinterpret_cast<const char*>(img.rgb.data()) + 3 * size_t(w * y),
                          3 * size_t(w)) == 0);
    }
  }
}

TEST_CASE("write_png writes the encoded bytes and leaves no temporary file") {
  const std::string dir = temp_dir("render_png");
  const Image img = gradient(9, 4);
  write_png(dir + "/a.png", img);
  CHECK(read_file_bytes(dir + "/a.png") == encode_png(img));
  CHECK_FALSE(fs::exists(dir + "/a.png.tmp"));
  const std::string e = error_of([&] { write_png(dir + "/no/such/folder/b.png", img); });
  CHECK(e.find("no/such/folder/b.png") != std::string::npos);
}

TEST_CASE("downsample averages each block, rounding half up") {
  Image img(2, 2, kBlack);
  set_pixel(img, 0, 0, {255, 1, 3});
  const Image small = downsample(img, 2);
  CHECK(small.width == 1);
  CHECK(small.at(0, 0) == Rgb{64, 0, 1});  // 255/4 = 63.75, 1/4 = 0.25, 3/4 = 0.75
  CHECK_THROWS_AS(downsample(Image(3, 2), 2), Error);
}

TEST_CASE("text stays in its box, a non-ASCII character is one '?', long text is elided") {
  CHECK(text_width("abc") == 17);
  CHECK(text_width("abc", 2) == 34);
  CHECK(text_width("\xc3\xa9") == text_width("?"));  // "é" in UTF-8
  CHECK(elide("runs/a/metrics.csv", 1000) == "runs/a/metrics.csv");
  CHECK(elide("runs/a/metrics.csv", text_width("...metrics.csv")) == "...metrics.csv");
  CHECK(elide("runs/\xc3\xa9/x", text_width("...x") + 3) == "...x");
  using Lines = std::vector<std::string>;
  CHECK(wrap("Quadric + Chamfer (lr 0.001)", text_width("Quadric + Chamfer", 2), 2) == Lines{"Quadric + Chamfer", "(lr 0.001)"});
  CHECK(wrap("abc_defgh_ij", text_width("abc_defg")) == Lines{"abc_", "defgh_ij"});  // after a '_' when one fits
  CHECK(wrap("abcdefgh", text_width("abc")) == Lines{"abc", "def", "gh"});
  CHECK(wrap("  ", 50).empty());
  Image img(60, 30);
  draw_text(img, 5, 4, "Ag9", kBlack, 2);
  int inside = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const bool in_box = x >= 5 && x < 5 + text_width("Ag9", 2) && y >= 4 && y < 4 + text_height(2);
      if (img.at(x, y) != kWhite) CHECK(in_box);
      inside += in_box && img.at(x, y) != kWhite;
    }
  CHECK(inside > 50);
  Image up(30, 60);
  draw_text_up(up, 4, 5, "Ag9", kBlack, 2);
  CHECK(non_white(up) == inside);  // the same pixels, turned
  for (int y = 0; y < up.height; ++y)
    for (int x = 0; x < up.width; ++x)
      if (up.at(x, y) != kWhite) CHECK((x >= 4 && x < 4 + text_height(2) && y >= 5 && y < 5 + text_width("Ag9", 2)));
}

TEST_CASE("a cube seen from the side covers its square and leaves the corners white") {
  MatrixX3d V;
  MatrixX3i F;
  centred_cube(V, F);
  Canvas canvas(200, 160);
  render_mesh(V, F, view_from_angles("side", 90.0, 0.0), canvas, {200, 200, 200});
  // The face x = 0.5 projects to a square of side scale() pixels, centred.
  const double s = canvas.scale();
  CHECK(std::abs(non_white(canvas.image) - s * s) < 4.0 * s);
  CHECK(canvas.image.at(100, 80) != kWhite);
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {199, 0}, {0, 159}, {199, 159}})
    CHECK(canvas.image.at(x, y) == kWhite);
  // Every standard view sees something at the centre and nothing in the corners.
  for (const View& view : standard_views()) {
    Canvas c(120, 100);
    render_mesh(V, F, view, c, {200, 200, 200});
    CHECK(c.image.at(60, 50) != kWhite);
    CHECK(c.image.at(0, 0) == kWhite);
    CHECK(c.image.at(119, 99) == kWhite);
  }
}

TEST_CASE("a torus seen along its axis leaves its hole white") {
  MatrixX3d V;
  MatrixX3i F;
  torus(48, 16, 0.6, 0.2, V, F);
  Canvas canvas(200, 200);
  render_mesh(V, F, view_from_angles("front", 0.0, 0.0), canvas, {200, 200, 200});
  const double s = canvas.scale();
  CHECK(canvas.image.at(100, 100) == kWhite);                   // the hole (radius 0.4)
  CHECK(canvas.image.at(100 + int(0.6 * s), 100) != kWhite);    // on the ring
  CHECK(canvas.image.at(100, 100 - int(0.6 * s)) != kWhite);
  CHECK(canvas.image.at(100 + int(0.9 * s), 100) == kWhite);    // outside (radius 0.8)
}

TEST_CASE("the z-buffer keeps the nearer triangle whatever the drawing order") {
  MatrixX3d near_V, far_V;
  MatrixX3i F;
  square(0.5, 0.3, near_V, F);  // the front view looks along -z: larger z is nearer
  square(0.8, -0.3, far_V, F);
  const View front = view_from_angles("front", 0.0, 0.0);
  const Rgb red{250, 0, 0}, green{0, 250, 0};
  for (const bool near_first : {true, false}) {
    Canvas c(100, 100);
    if (near_first) render_mesh(near_V, F, front, c, red);
    render_mesh(far_V, F, front, c, green);
    if (!near_first) render_mesh(near_V, F, front, c, red);
    CHECK(c.image.at(50, 50).r > 0);  // red, lit
    CHECK(c.image.at(50, 50).g == 0);
    CHECK(c.image.at(50 + int(0.65 * c.scale()), 50).g > 0);  // only the far square reaches here
  }
  // Points too: the nearer sphere wins.
  MatrixX3d P(2, 3);
  P << 0, 0, -0.5, 0, 0, 0.5;
  Canvas c(60, 60);
  render_points(P, front, c, red, 8.0, std::vector<Rgb>{green, red});
  CHECK(c.image.at(30, 30).g == 0);
}

TEST_CASE("rendering is deterministic: the same scene gives the same bytes") {
  MatrixX3d V;
  MatrixX3i F;
  torus(24, 8, 0.6, 0.25, V, F);
  auto draw = [&] {
    const Eigen::VectorXi patch = Eigen::VectorXi::LinSpaced(V.rows(), 0, int(V.rows()) - 1) / 24;
    return render_comparison({.V = V, .F = F, .recon = V * 0.9, .recon_patch = patch, .patch_V = V, .patch_F = F,
                              .title = "torus"});
  };
  const Image a = draw(), b = draw();
  CHECK(a.width == 900);
  CHECK(a.height == 30 + 4 * 220);
  CHECK(a.rgb == b.rgb);
  CHECK(encode_png(a) == encode_png(b));
}

TEST_CASE("the figure grid: its size from its rows and columns, each column framed to show all of it, the same bytes") {
  MatrixX3d V, far(1, 3);
  MatrixX3i F;
  centred_cube(V, F);
  far << 3.0, 0.0, 0.0;  // far outside the unit sphere, to the right of the front 3/4 view
  const GridRow cube{"", V, F, {200, 200, 200}, {}}, point{"", far, {}, {250, 0, 0}, {}};
  const FigureGrid g{.row_labels = {"input", "a row label long enough to wrap"},
                     .column_labels = {"cube", "cube, then a far point"},
                     .cells = {{{cube}, "8 faces"}, {{cube}, ""}, {{}, "nothing"}, {{point}, "far"}},
                     .view = standard_views()[0],
                     .legend = {{"legend", kBlack}}};
  const Image img = render_figure_grid(g);
  CHECK(img.width == kFigureLabelWidth + 2 * kFigureCellWidth);
  CHECK(img.height == kFigureHeader + 2 * kFigureCellHeight);
  CHECK(img.rgb == render_figure_grid(g).rgb);
  // Coloured (not grey or white) and drawn pixels of a cell's drawing, rules and caption left out.
  auto pixels = [&](int c, int r, bool red) {
    int n = 0;
    const int x0 = kFigureLabelWidth + kFigureCellWidth * c, y0 = kFigureHeader + kFigureCellHeight * r;
    for (int y = y0 + 1; y < y0 + kFigureCellHeight - 40; ++y)
      for (int x = x0 + 1; x < x0 + kFigureCellWidth; ++x) {
        const Rgb p = img.at(x, y);
        n += red ? p.r > 2 * p.g + 40 : p != kWhite;
      }
    return n;
  };
  CHECK(pixels(0, 0, false) > 2 * pixels(1, 0, false));  // the cube alone is framed larger ...
  CHECK(pixels(1, 0, false) > 1000);                      // ... than beside the far point,
  CHECK(pixels(1, 1, true) > 20);                         // which is in the picture
  CHECK(pixels(0, 1, false) == 0);
  // 9 table rows and the input row by 4 shapes: at most ~2400 pixels wide.
  const FigureGrid big{.row_labels = std::vector<std::string>(10, "row"), .column_labels = std::vector<std::string>(4, "shape"),
                       .cells = std::vector<FigureCell>(40), .view = standard_views()[0], .legend = {}};
  const Image b = render_figure_grid(big);
  CHECK(b.width == 2330);
  CHECK(b.height == kFigureHeader + 10 * kFigureCellHeight);
  FigureGrid wrong = big;
  wrong.cells.pop_back();
  CHECK(error_of([&] { render_figure_grid(wrong); }).find("expected 40 cells (10 rows by 4 columns), got 39") != std::string::npos);
}

TEST_CASE("render_comparison refuses a patch list of the wrong length and a mesh without faces") {
  MatrixX3d V;
  MatrixX3i F;
  centred_cube(V, F);
  const std::string e =
      error_of([&] { render_comparison({.V = V, .F = F, .recon = V, .recon_patch = Eigen::VectorXi::Zero(3)}); });
  CHECK(e.find("expected 8 patch indices (one per reconstructed point) or none, got 3") != std::string::npos);
  CHECK(error_of([&] { render_comparison({.V = V}); }).find("no faces") != std::string::npos);
}

TEST_CASE("the loss plot of a small metrics.csv is written, missing test cells and all") {
  const std::string dir = temp_dir("render_curves");
  const std::string csv = write_text(dir, "metrics.csv",
                                     "epoch,lr,train_loss,train_chamfer,train_quadric,"
                                     "test_loss,test_chamfer,test_quadric\n"
                                     "1,0.001,3.5,2.5,1.0,,,\n"
                                     "2,0.001,2.0,1.5,0.5,2.2,1.6,0.6\n"
                                     "3,0.001,1.2,1.0,0.2,,,\n"
                                     "4,0.0008,0.9,0.8,0.1,1.0,0.85,0.15\n");
  render_loss_curves(csv, dir + "/curves.png");
  const ParsedPng p = parse_png(read_file_bytes(dir + "/curves.png"));
  CHECK(p.width == 900);
  CHECK(p.height == 560);
  // Same table, same picture; the table reads as written.
  const MetricsTable t = read_metrics_csv(csv);
  CHECK(t.rows() == 4);
  CHECK(std::isnan((*t.column("test_loss"))[0]));
  CHECK((*t.column("train_quadric"))[3] == 0.1);
  const Image plot = render_loss_curves(t, "x");
  CHECK(plot.rgb == render_loss_curves(t, "x").rgb);
  // One colour per term (total, chamfer, quadric) and no fourth.
  auto pixels_of = [&](Rgb c) {
    int n = 0;
    for (int y = 0; y < plot.height; ++y)
      for (int x = 0; x < plot.width; ++x) n += plot.at(x, y) == c;
    return n;
  };
  for (int term = 0; term < 3; ++term) CHECK(pixels_of(category_colour(term)) > 100);
  CHECK(pixels_of(category_colour(3)) == 0);
}

TEST_CASE("bad metrics files give errors that name the file, line and column") {
  const std::string dir = temp_dir("render_curves_bad");
  const std::string header = "epoch,lr,train_loss,test_loss\n";
  struct Case {
    const char* name;
    std::string text;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"short_row.csv", header + "1,0.1,2.0,1.0\n2,0.1,1.0\n", "short_row.csv:3: expected 4 comma-separated cells"},
      {"word.csv", header + "1,0.1,abc,1.0\n",
       "word.csv:2: column 'train_loss': expected a number or nothing, found 'abc'"},
      {"no_epoch.csv", header + ",0.1,2.0,1.0\n", "no_epoch.csv:2: expected an epoch number"},
      {"header.csv", "step,lr,train_loss\n1,0.1,2\n", "header.csv:1: expected a header starting with 'epoch'"},
      {"twice.csv", "epoch,train_loss,train_loss\n", "twice.csv:1: expected distinct non-empty column names"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of([&] { read_metrics_csv(write_text(dir, c.name, c.text)); });
    INFO(e);
    CHECK(e.find(c.message) != std::string::npos);
  }
  const std::string missing = error_of([&] { render_loss_curves(dir + "/missing.csv", dir + "/x.png"); });
  CHECK(missing.find("missing.csv") != std::string::npos);
  const MetricsTable no_rows = read_metrics_csv(write_text(dir, "e.csv", header));
  const std::string empty = error_of([&] { render_loss_curves(no_rows, "t"); });
  CHECK(empty.find("nothing to plot") != std::string::npos);
}

TEST_CASE("the sharp-edge picture: green where the points reach an edge, red where they miss, the same bytes") {
  MatrixX3d V;
  MatrixX3i F;
  centred_cube(V, F);
  // A reconstruction that covers only the cube's bottom edges (z = -0.5), densely.
  const SharpSamples all = sharp_edge_samples(V, sharp_edges(V, F), 0.002);
  std::vector<Eigen::Index> bottom;
  for (Eigen::Index i = 0; i < all.points.rows(); ++i)
    if (all.points(i, 2) < -0.49) bottom.push_back(i);
  const MatrixX3d part = all.points(bottom, Eigen::all);
  // Pixels of the sample row (the second) that are clearly red / green.
  auto count = [](const Image& img, bool red) {
    int n = 0;
    for (int y = 30 + 220; y < 30 + 440; ++y)
      for (int x = 0; x < img.width; ++x) {
        const Rgb c = img.at(x, y);
        n += red ? c.r > 60 && c.r > 2 * c.g && c.r > 2 * c.b : c.g > 60 && c.g > 2 * c.r && c.g > 3 * c.b / 2;
      }
    return n;
  };
  const Image img = render_sharp_recall({.V = V, .F = F, .recon = part, .title = "cube"});
  CHECK(img.width == 900);
  CHECK(img.height == 30 + 3 * 220);
  CHECK(count(img, false) > 200);
  CHECK(count(img, true) > 200);
  CHECK(count(render_sharp_recall({.V = V, .F = F, .recon = all.points}), true) == 0);
  CHECK(count(render_sharp_recall({.V = V, .F = F, .recon = all.points.array() + 5.0}), false) == 0);
  const std::string dir = temp_dir("render_sharp");
  write_png(dir + "/sharp.png", img);
  CHECK(read_file_bytes(dir + "/sharp.png") == encode_png(render_sharp_recall({.V = V, .F = F, .recon = part, .title = "cube"})));
  CHECK(error_of([&] { render_sharp_recall({.V = V, .F = F}); }).find("no reconstructed points") != std::string::npos);
}

}  // namespace qloss::test
