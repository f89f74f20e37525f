// test_experiment.cpp: `qloss experiment table1 --quick` end to end — the files it writes, rows that
// differ, the calibration recorded, the figures' sizes, evaluations reused only while their record
// holds, and an interrupted experiment continued to the same bytes.
#include <doctest/doctest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "tests/test_util.h"
#include "tests/tools/run_qloss.h"
#include "tools/experiment/experiment.h"
#include "tools/render/figure_grid.h"
#include "tools/train/trainer.h"

namespace qloss::test {

namespace fs = std::filesystem;

static int count_lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

static int count_of(const std::string& text, const std::string& part) {
  int n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// A PNG's width and height, from its IHDR chunk.
static std::pair<int, int> png_size(const std::string& path) {
  const std::string b = bytes_of(path);
  REQUIRE(b.size() > 24);
  auto be32 = [&](size_t at) {
    return int(uint8_t(b[at])) << 24 | int(uint8_t(b[at + 1])) << 16 | int(uint8_t(b[at + 2])) << 8 | int(uint8_t(b[at + 3]));
  };
  return {be32(16), be32(20)};
}

// A file's inode and modification time: a file written again (atomically: a new inode) differs.
static std::string stamp(const std::string& path) {
  struct stat st {};
  REQUIRE(::stat(path.c_str(), &st) == 0);
  return std::to_string(st.st_ino) + "@" + std::to_string(st.st_mtim.tv_sec) + "." + std::to_string(st.st_mtim.tv_nsec);
}

TEST_CASE("experiment table1 --quick: every row is trained and evaluated and tabulated and drawn and the rows differ") {
  const std::string out = temp_dir("table1_quick");
  const Ran r = run_qloss("experiment table1 --quick --out " + out);
  INFO(r.output);
  REQUIRE(r.code == 0);
  const std::vector<ExperimentRow> rows = table1_rows(1e-3, 1e-4);
  REQUIRE(rows.size() == 9);  // the paper's 7, and the two quadric rows again at lr 1e-3
  for (const char* f : {"table1.md", "table1.csv", "table1.png", "experiment.json"}) CHECK(fs::exists(out + "/" + f));
  // The figures: 4 test shapes by the input row and the 9 rows, and by the 9 rows.
  const int width = kFigureLabelWidth + 4 * kFigureCellWidth;
  CHECK(width <= 2400);
  CHECK(png_size(out + "/table1.png") == std::pair{width, kFigureHeader + 10 * kFigureCellHeight});
  CHECK(png_size(out + "/table1_sharp.png") == std::pair{width, kFigureHeader + 9 * kFigureCellHeight});
  const std::string csv = bytes_of(out + "/table1.csv");
  CHECK(count_lines(csv) == 1 + int(rows.size()));  // header, one block of 9 rows
  const std::string md = bytes_of(out + "/table1.md");
  for (const ExperimentRow& row : rows) {
    CHECK_MESSAGE(md.find("| " + row.label + " |") != std::string::npos, row.label);
    CHECK(fs::exists(out + "/rows/" + row.id + "/eval_data/eval.csv"));
  }
  // Rows differ: no two rows end with the same model.
  std::set<std::string> models;
  for (const ExperimentRow& row : rows) models.insert(bytes_of(out + "/rows/" + row.id + "/last.safetensors"));
  CHECK(models.size() == rows.size());
  // A two-term row records its weight and how it was found; the weight is what config.json holds.
  const TrainConfig qc = load_config(out + "/rows/quadric_chamfer/config.json");
  CHECK(qc.weights.chamfer == 1.0);
  CHECK(qc.weights.quadric > 0.0);
  CHECK(qc.weights.quadric != 1.0);
  CHECK(qc.calibration.find("mean chamfer / mean quadric") != std::string::npos);
  CHECK(qc.lr == doctest::Approx(1e-4));
  CHECK(load_config(out + "/rows/chamfer/config.json").lr == doctest::Approx(1e-3));
  CHECK(load_config(out + "/rows/chamfer/config.json").calibration.empty());
  // The same command again keeps everything: nothing retrained, nothing evaluated again (one line
  // per reused evaluation, eval.csv not rewritten), the same table.
  std::vector<std::string> stamps;
  for (const ExperimentRow& row : rows) stamps.push_back(stamp(out + "/rows/" + row.id + "/eval_data/eval.csv"));
  const Ran again = run_qloss("experiment table1 --quick --out " + out);
  INFO(again.output);
  REQUIRE(again.code == 0);
  CHECK(count_of(again.output, ": reused ") == int(rows.size()));
  CHECK(again.output.find("evaluated ") == std::string::npos);
  for (size_t i = 0; i < rows.size(); ++i) CHECK(stamp(out + "/rows/" + rows[i].id + "/eval_data/eval.csv") == stamps[i]);
  CHECK(bytes_of(out + "/table1.csv") == csv);
  fs::remove_all(out);
}

TEST_CASE("experiment table1: a row trained further alone is evaluated again, and a stale or damaged record is not reused") {
  const std::string out = temp_dir("table1_cache");
  const std::string cmd = "experiment table1 --quick --threads 2 --out " + out;
  const std::string q = out + "/rows/quadric_chamfer/eval_data/", c = out + "/rows/chamfer/eval_data/";
  REQUIRE(run_qloss(cmd + " --rows quadric_chamfer --epochs 3").code == 0);
  const std::string q_stamp = stamp(q + "eval.csv");
  // quadric_chamfer has its 3 epochs already: kept; chamfer is trained to 2 and evaluated.
  const Ran two = run_qloss(cmd + " --rows quadric_chamfer,chamfer --epochs 2");
  INFO(two.output);
  REQUIRE(two.code == 0);
  CHECK(two.output.find("quadric_chamfer on data: reused ") != std::string::npos);
  CHECK(two.output.find("evaluated chamfer on data (epoch 2, step 2)") != std::string::npos);
  // --epochs grows: chamfer continues to 3 and is evaluated again, quadric_chamfer is not.
  const std::string c_stamp = stamp(c + "eval.csv");
  const Ran three = run_qloss(cmd + " --rows quadric_chamfer,chamfer --epochs 3");
  INFO(three.output);
  REQUIRE(three.code == 0);
  CHECK(count_of(three.output, ": reused ") == 1);
  CHECK(three.output.find("quadric_chamfer on data: reused ") != std::string::npos);
  CHECK(three.output.find("evaluated chamfer on data (epoch 3, step 3)") != std::string::npos);
  CHECK(stamp(q + "eval.csv") == q_stamp);
  CHECK(stamp(c + "eval.csv") != c_stamp);
  // A record that names another checkpoint, and an eval.csv cut short: both evaluated again, to the same bytes.
  const std::string q_csv = bytes_of(q + "eval.csv"), c_csv = bytes_of(c + "eval.csv");
  std::string record = bytes_of(c + "source.json");
  const std::string epoch3 = "\"epoch\": \"3\"";
  const size_t at = record.find(epoch3);
  REQUIRE(at != std::string::npos);
  record.replace(at, epoch3.size(), "\"epoch\": \"2\"");
  std::ofstream(c + "source.json", std::ios::binary) << record;
  std::ofstream(q + "eval.csv", std::ios::binary) << q_csv.substr(0, q_csv.size() / 2);
  const Ran again = run_qloss(cmd + " --rows quadric_chamfer,chamfer --epochs 3");
  INFO(again.output);
  REQUIRE(again.code == 0);
  CHECK(count_of(again.output, ": reused ") == 0);
  CHECK(bytes_of(q + "eval.csv") == q_csv);
  CHECK(bytes_of(c + "eval.csv") == c_csv);
  fs::remove_all(out);
}

TEST_CASE("experiment table1: interrupted and run again it ends with the bytes of an uninterrupted run") {
  const std::string a = temp_dir("table1_whole"), b = temp_dir("table1_cut");
  const std::string rows = " --rows quadric_chamfer,chamfer --epochs 3";
  REQUIRE(run_qloss("experiment table1 --quick --out " + a + rows + " --threads 2").code == 0);
  const Ran cut = run_qloss("experiment table1 --quick --out " + b + rows + " --threads 2 --stop-after-steps 2");
  INFO(cut.output);
  REQUIRE(cut.code == 130);
  CHECK(cut.output.find("run the same command again") != std::string::npos);
  CHECK_FALSE(fs::exists(b + "/rows/chamfer"));  // the second row had not started
  const Ran rest = run_qloss("experiment table1 --quick --out " + b + rows + " --threads 1");
  INFO(rest.output);
  REQUIRE(rest.code == 0);
  for (const char* row : {"quadric_chamfer", "chamfer"}) {
    CHECK(bytes_of(a + "/rows/" + row + "/last.safetensors") == bytes_of(b + "/rows/" + row + "/last.safetensors"));
    CHECK(bytes_of(a + "/rows/" + row + "/metrics.csv") == bytes_of(b + "/rows/" + row + "/metrics.csv"));
    // The evaluation too (table1.csv differs: it holds the seconds each row took).
    CHECK(bytes_of(a + "/rows/" + row + "/eval_data/eval.csv") == bytes_of(b + "/rows/" + row + "/eval_data/eval.csv"));
  }
  // Other settings into the same folder are refused (only --epochs, --rows and --threads may change).
  const Ran other = run_qloss("experiment table1 --quick --out " + b + rows + " --seed 2");
  CHECK(other.code == 2);
  CHECK(other.output.find("other settings") != std::string::npos);
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace qloss::test
