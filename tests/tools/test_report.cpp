// test_report.cpp: qloss report (issue #31) — its pieces in-process (escaping, base64, quantised
// positions, the shapes picked, the SVG curves, Markdown tables), then whole pages of a run and of
// an experiment opened in headless Chromium (headless_chromium.h), checked as a person would see
// them: no JavaScript error, every layer drew its triangles and points and lit pixels, each toggle,
// the switch of a view's source and a zoom changed the drawing (the zoom on both linked views), one
// curve point per epoch, and hostile names (a "</script>" in the data path, quotes and markup in a
// shape's name) shown as text. Without chromium the browser cases skip (exit 77).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/io/file_bytes.h"
#include "core/io/json.h"
#include "tests/tools/headless_chromium.h"
#include "tests/tools/run_qloss.h"
#include "tools/render/metrics_csv.h"
#include "tools/report/geometry_blob.h"
#include "tools/report/html_text.h"
#include "tools/report/run_report.h"
#include "tools/report/shape_view.h"
#include "tools/report/svg_curves.h"
#include "tools/train/evaluate.h"

namespace qloss::test {

namespace fs = std::filesystem;

static size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST_CASE("report: names are escaped as HTML text and as JSON inside a script") {
  CHECK(escape_html("a</script>\"'&b") == "a&lt;/script&gt;&quot;&#39;&amp;b");
  const std::string hostile = "x</script><!--\"'&\xE2\x80\xA8";
  Json j = Json::object();
  j.set("name", Json::string(hostile));
  const std::string safe = json_for_script(to_json(j));
  CHECK(safe.find('<') == std::string::npos);
  CHECK(safe.find('>') == std::string::npos);
  CHECK(safe.find('&') == std::string::npos);
  CHECK(safe.find("\xE2\x80\xA8") == std::string::npos);
  CHECK(parse_json(safe, "escaped").at("name").as_string() == hostile);  // JSON.parse reads the same value
}

TEST_CASE("report: base64 as RFC 4648 with padding") {
  CHECK(base64("") == "");
  CHECK(base64("f") == "Zg==");
  CHECK(base64("fo") == "Zm8=");
  CHECK(base64("foo") == "Zm9v");
  CHECK(base64("foobar") == "Zm9vYmFy");
  CHECK(base64(std::string("\xff\x00\x10", 3)) == "/wAQ");
}

TEST_CASE("report: 16-bit positions keep each coordinate within half a step of its axis range") {
  MatrixX3d P(4, 3);
  P << -0.9, 0.1, 0.3, 0.7, -0.2, 0.31, 0.123456, 0.5, -0.99, 0.0, 0.0, 0.0;
  const Json blob = positions_blob(P);
  CHECK(blob.at("n").as_int64() == 4);
  const MatrixX3d Q = dequantised(blob);
  for (int k = 0; k < 3; ++k) {
    const double step = (P.col(k).maxCoeff() - P.col(k).minCoeff()) / 65535;
    CHECK((Q.col(k) - P.col(k)).cwiseAbs().maxCoeff() <= 0.5 * step + 1e-12);
    CHECK(Q.col(k).minCoeff() == doctest::Approx(P.col(k).minCoeff()));
  }
}

TEST_CASE("report: the shapes shown are the best, the median and the worst by Chamfer, then the first") {
  const std::vector<Pick> p = report_picks({5, 1, 9, 3, 7, 1}, 5);
  REQUIRE(p.size() == 5);
  CHECK(p[0].index == 1);  // best (the first of the two 1s)
  CHECK(p[1].index == 3);  // median: sorted 1 1 3 5 7 9, the lower middle one is 3
  CHECK(p[2].index == 2);  // worst
  CHECK(p[3].index == 0);
  CHECK(p[4].index == 4);
  CHECK(p[3].why == "first in test.txt");
  CHECK(report_picks({2, 1}, 6).size() == 2);
  CHECK(report_picks({2, 1, 3}, 1)[0].index == 1);
}

TEST_CASE("report: the loss curves have one point per epoch with its value on hover") {
  const MetricsTable m = parse_metrics_csv("epoch,lr,train_loss,test_loss\n1,1e-3,0.5,\n2,1e-3,0.25,0.4\n3,1e-3,0.125,0.3\n",
                                           "metrics.csv");
  const std::string svg = loss_curves_svg(m);
  CHECK(count_of(svg, "<circle class=\"point train\"") == 3);
  CHECK(count_of(svg, "<circle class=\"point test\"") == 2);  // epoch 1 has no test loss
  CHECK(svg.find("<title>epoch 2, test loss 0.4</title>") != std::string::npos);
}

TEST_CASE("report: qloss's Markdown tables become escaped HTML tables") {
  const std::string h = markdown_to_html("# T <x>\n\n| metric | median |\n|---|---|\n| CD `a` | 1.5 |\n\ntext & more\n");
  CHECK(h.find("<h2>T &lt;x&gt;</h2>") != std::string::npos);
  CHECK(h.find("<tr><th>metric</th><th>median</th></tr>") != std::string::npos);
  CHECK(h.find("<tr><td>CD <code>a</code></td><td>1.5</td></tr>") != std::string::npos);
  CHECK(h.find("<p>text &amp; more</p>") != std::string::npos);
  CHECK(h.find("---") == std::string::npos);
}

// ---- whole pages in a browser ----

const std::string kHostileName = "hex\"nut'<b>bold&amp;<!--";

// Generated parts in a folder whose path holds "</script>", one test shape renamed to kHostileName,
// and a run (in that folder too) trained two epochs on them (a second model, whose reconstruction differs).
struct Fixture {
  std::string data, run, shipped = std::string(QLOSS_SOURCE_DIR) + "/data/models/lite";
};

static Fixture make_fixture(const std::string& tag) {
  Fixture f;
  const std::string base = temp_dir("report_" + tag);
  f.data = base + "/a</script><b>'\"/parts";
  f.run = base + "/a</script><b>'\"/run";  // its path is in the page's data: the label of its reconstructions
  const Ran prep = run_qloss("prep --synthetic 10 --test-fraction 0.4 --threads 2 --out " + shell_quoted(f.data));
  REQUIRE_MESSAGE(prep.code == 0, prep.output);
  std::vector<std::string> test = read_split(f.data, "test");
  REQUIRE(test.size() >= 3);
  Sample s = load_sample(sample_path(f.data, test[0]));
  s.name = kHostileName;
  save_sample(sample_path(f.data, s.name), s);
  std::ofstream(f.data + "/test.txt", std::ios::app) << s.name << "\n";
  const Ran train = run_qloss("train --data " + shell_quoted(f.data) +
                              " --preset lite --encoder-points 256 --batch 3 --epochs 2 --threads 2 --out " + shell_quoted(f.run));
  REQUIRE_MESSAGE(train.code == 0, train.output);
  return f;
}

// The page's self-test record after Chromium ran it, with the checks every page passes.
static Json open_in_chromium(const std::string& chromium, const ReportPage& page, const std::string& tag) {
  const std::string html = report_html(page), path = temp_dir("report_page_" + tag) + "/report.html";
  write_file_bytes(path, html);
  CHECK(count_of(html, "</script>") == 3);  // the error capture, the data, viewer.js: no name broke out
  const Ran r = dump_dom(chromium, path);
  REQUIRE_MESSAGE(r.code == 0, r.output.substr(0, 2000));
  CHECK(pre_text(r.output, "qloss-errors") == "");
  CHECK(r.output.find("<b>") == std::string::npos);  // markup in a name or path stays text
  const std::string text = pre_text(r.output, "qloss-selftest");
  REQUIRE_MESSAGE(text.size() > 2, "no self-test record: ", r.output.substr(0, 3000));
  return parse_json(text, "the page's self-test");
}

static int64_t at(const Json& j, const char* layer, const char* side, const char* what) {
  return j.at("solo").at(layer).at(side).at(what).as_int64();
}

// Every layer alone drew what the data holds, with lit pixels; each toggle changed the drawing;
// a zoom on one view moved both (linked cameras) and a reset brought the first drawing back.
static void check_shape(const Json& got, const Json& view, bool patches_lit) {
  CAPTURE(view.at("name").as_string());
  CHECK(got.at("name").as_string() == view.at("name").as_string());
  const ViewCounts want = view_counts(view);
  CHECK(at(got, "mesh", "left", "triangles") == want.mesh_triangles);
  CHECK(at(got, "mesh", "left", "points") == 0);
  CHECK(at(got, "mesh", "left", "pixels") > 1000);
  CHECK(at(got, "vertices", "left", "points") == want.vertices);
  CHECK(at(got, "vertices", "left", "pixels") > 100);
  CHECK(at(got, "sharp", "left", "points") == want.sharp_samples);
  CHECK(at(got, "sharp", "right", "points") == want.sharp_samples);
  CHECK(at(got, "points", "right", "points") == want.recon_points);
  CHECK(at(got, "points", "right", "pixels") > 0);
  CHECK(at(got, "patches", "right", "triangles") == want.patch_triangles);
  if (patches_lit) CHECK(at(got, "patches", "right", "pixels") > 1000);
  for (const char* layer : {"mesh", "points", "patches", "vertices"}) {
    CAPTURE(layer);
    CHECK(at(got, layer, "left", "triangles") + at(got, layer, "left", "points") +
              at(got, layer, "right", "triangles") + at(got, layer, "right", "points") > 0);
  }
  const Json &initial = got.at("initial"), &zoomed = got.at("zoomed");
  for (const auto& [layer, drawn] : got.at("toggled").as_object()) {
    CAPTURE(layer);
    CHECK((drawn.at("left").at("hash").as_int64() != initial.at("left").at("hash").as_int64() ||
           drawn.at("right").at("hash").as_int64() != initial.at("right").at("hash").as_int64()));
  }
  CHECK(zoomed.at("left").at("hash").as_int64() != initial.at("left").at("hash").as_int64());
  CHECK(zoomed.at("right").at("hash").as_int64() != initial.at("right").at("hash").as_int64());
  CHECK(got.at("restored").at("left").at("hash").as_int64() == initial.at("left").at("hash").as_int64());
  if (view.at("recons").as_array().size() > 1)
    CHECK(got.at("switched").at("right").at("hash").as_int64() != initial.at("right").at("hash").as_int64());
}

TEST_CASE("report: a run's page draws every layer in headless Chromium") {
  const std::string chromium = find_chromium();
  if (chromium.empty()) return skip("chromium not found (tools/install_deps.sh installs it; or set QLOSS_CHROMIUM)");
  const Fixture f = make_fixture("run");
  ReportOptions o;
  o.target = f.shipped;  // the shipped model's patches cover the shapes: each toggle shows
  o.data = f.data;
  o.shapes = 4;
  o.compare = {f.run};
  const ReportPage page = run_report(o);
  REQUIRE(page.shapes.size() == 4);
  bool hostile_shown = false;
  for (const Json& v : page.shapes) hostile_shown |= v.at("name").as_string() == kHostileName;
  CHECK(hostile_shown);  // the first ones of test.txt: the renamed shape is among them or picked
  const Json got = open_in_chromium(chromium, page, "run");
  REQUIRE(got.at("shapes").as_array().size() == page.shapes.size());
  for (size_t i = 0; i < page.shapes.size(); ++i) check_shape(got.at("shapes").as_array()[i], page.shapes[i], true);
  const MetricsTable curves = read_metrics_csv(f.shipped + "/metrics.csv");
  CHECK(got.at("curve_points").at("train").as_int64() == int64_t(curves.rows()));  // one point per epoch
}

// An experiment folder as qloss experiment table1 leaves it, with two rows: the shipped model and
// the run of the fixture, each evaluation's eval.csv made up (only the names and Chamfer are used).
TEST_CASE("report: an experiment's page switches between rows in headless Chromium") {
  const std::string chromium = find_chromium();
  if (chromium.empty()) return skip("chromium not found (tools/install_deps.sh installs it; or set QLOSS_CHROMIUM)");
  const Fixture f = make_fixture("experiment");
  const std::string dir = temp_dir("report_experiment_dir");
  const std::vector<std::string> test = read_split(f.data, "test");
  const std::pair<const char*, std::string> rows[] = {{"quadric_chamfer", f.shipped}, {"chamfer", f.run}};
  for (const auto& [id, from] : rows) {
    fs::create_directories(dir + "/rows/" + id);
    for (const char* file : {"config.json", "metrics.csv", "last.safetensors", "model.safetensors"})
      if (fs::exists(from + "/" + file)) fs::copy_file(from + "/" + file, dir + "/rows/" + id + "/" + file);
    std::vector<ShapeMetrics> m(test.size());
    for (size_t i = 0; i < test.size(); ++i) m[i].name = test[i], m[i].chamfer_x1e3 = double((i * 7) % 5);
    write_evaluation(m, dir + "/rows/" + id + "/eval_parts", "made up");
  }
  write_file_bytes(dir + "/experiment.json", "{\"experiment\": \"table1\", \"tests\": [\"elsewhere\"]}");
  write_file_bytes(dir + "/table1.csv", "block,row,label\nparts,quadric_chamfer,Quadric + Chamfer <i>\nparts,chamfer,Chamfer\n");
  write_file_bytes(dir + "/table1.md", "# Table 1\n\n| row | CD |\n|---|---|\n| Quadric + Chamfer <i> | 1 |\n");
  ReportOptions o;
  o.target = dir;
  o.data = f.data;
  o.shapes = 3;
  REQUIRE(is_experiment_folder(dir));
  const ReportPage page = experiment_report(o);
  REQUIRE(page.shapes.size() == 3);
  CHECK(page.shapes[0].at("recons").as_array().at(0).at("label").as_string() == "Quadric + Chamfer <i>");
  const std::string html = report_html(page);
  CHECK(html.find("<td>Quadric + Chamfer &lt;i&gt;</td>") != std::string::npos);  // table1.md's table, escaped
  const Json got = open_in_chromium(chromium, page, "experiment");
  REQUIRE(got.at("shapes").as_array().size() == 3);
  for (size_t i = 0; i < page.shapes.size(); ++i) check_shape(got.at("shapes").as_array()[i], page.shapes[i], true);
  CHECK(got.at("curve_points").at("train").as_int64() == 300 + 2);  // every row's curves: the run's 2 epochs, the model's 300
}

}  // namespace qloss::test
