// test_robustness.cpp: what must survive a crash, a numerical fault or bad input (issue #6).
//
// The `qloss` binary (QLOSS_BINARY) is killed with SIGKILL at chosen points through the test-only
// QLOSS_TEST_CRASH=K:B of core/io/atomic_file.h — including in the middle of a checkpoint and between
// a complete temporary file and its rename — and resumed: every checkpoint must load at every
// moment, and the resumed run must end with the bytes of a run never interrupted. An interrupted
// `qloss prep` run again must skip what is complete and remake the rest, and give the bytes of a
// prep never interrupted (generated meshes, and real ABC meshes when ../shared has them; skipped
// otherwise). A run with --checkpoint-every killed after a mid-epoch checkpoint resumes from it to
// the same bytes; SIGTERM and SIGUSR1 save and stop as Ctrl-C does. A NaN planted in a loss,
// a gradient or a parameter (--inject-nan, inject_nan.h) must stop training naming the step and
// the tensor, and leave the last good checkpoint. Degenerate meshes must be dropped at prep.
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/io/safetensors.h"
#include "geometry/write_obj.h"
#include "nn/autoencoder.h"
#include "tests/tools/run_qloss.h"
#include "tests/tools/tiny_dataset.h"
#include "tools/prep/prep_pipeline.h"
#include "tools/train/trainer.h"

namespace qloss::test {

namespace fs = std::filesystem;

// The run folder's checkpoint, when there is one, loads: complete, checksum intact.
static void check_checkpoints_whole(const std::string& run, const std::string& when) {
  const std::string path = run + "/last.safetensors";
  if (fs::exists(path)) CHECK_NOTHROW_MESSAGE(load_safetensors(path), when, ": ", path);
}

TEST_CASE("crash: qloss train killed at any point, even mid-checkpoint, resumes bit-identical") {
  const std::string data = tiny_dataset("crash"), base = temp_dir("crash_train");
  const std::string whole = base + "/whole", cut = base + "/cut";
  REQUIRE(run_qloss(train_flags(data, whole)).code == 0);

  // Atomic writes of a fresh run: 1 config.json, 2 the first last.safetensors, 3 metrics.csv,
  // 4 timing.csv, then per epoch metrics.csv, timing.csv, last.safetensors. A resumed run starts
  // with metrics.csv and timing.csv.
  struct Kill {
    const char* crash;  // QLOSS_TEST_CRASH
    const char* what;
  };
  const Kill kills[] = {
      {"2:100", "fresh, 100 bytes into the first checkpoint"},
      {"3:0", "restarted (no checkpoint yet), before metrics.csv"},
      {"5:300", "resumed, 300 bytes into epoch 1's last.safetensors"},
      {"5:rename", "resumed, epoch 1's last.safetensors complete but not renamed"},
      {"4:10", "resumed, epoch 1's metrics.csv renamed, timing.csv cut"},
      {"", "resumed, stopped as by Ctrl-C in epoch 2 (--stop-after-steps 7)"},
      {"5:rename", "resumed, epoch 2's last.safetensors complete but not renamed"},
  };
  bool first = true;
  for (const Kill& k : kills) {
    const std::string env = *k.crash ? std::string("QLOSS_TEST_CRASH=") + k.crash : "";
    const Ran r = first ? run_qloss(train_flags(data, cut), env)
                        : run_qloss("train --threads 1 --resume " + cut + (env.empty() ? " --stop-after-steps 7" : ""), env);
    CHECK_MESSAGE(r.code == (env.empty() ? 130 : 128 + SIGKILL), k.what, "\n", r.output);
    check_checkpoints_whole(cut, k.what);
    first = false;
  }
  const Ran done = run_qloss("train --threads 1 --resume " + cut);
  REQUIRE_MESSAGE(done.code == 0, done.output);
  CHECK(bytes_of(cut + "/metrics.csv") == bytes_of(whole + "/metrics.csv"));
  CHECK(bytes_of(cut + "/last.safetensors") == bytes_of(whole + "/last.safetensors"));
}

// --checkpoint-every 0 saves after every step but an epoch's last, so the atomic writes are known:
// fresh, 1 config.json, 2 the first last.safetensors, 3 metrics.csv, 4 timing.csv, 5 - 8 after
// steps 1 - 4 (5 batches of 3 an epoch), then epoch 1's 9 metrics.csv, 10 timing.csv, 11
// last.safetensors; resumed, 1 metrics.csv, 2 timing.csv, then a checkpoint after each step.
TEST_CASE("crash: killed after a --checkpoint-every checkpoint, qloss train resumes from it bit-identical") {
  const std::string data = tiny_dataset("crash_every"), base = temp_dir("crash_every");
  const std::string whole = base + "/whole", cut = base + "/cut";
  REQUIRE(run_qloss(train_flags(data, whole)).code == 0);  // the default: no checkpoint mid-epoch here
  struct Kill {
    const char* crash;
    int64_t epoch, position;  // where the checkpoint left continues
  };
  // 100 bytes into the checkpoint after step 3; resumed (epoch 1, batch 3: writes 3 and 4 after
  // steps 3 and 4, 5 - 7 epoch 1's end, 8 after step 6), just before the rename of the one after
  // step 7 (epoch 2, batch 2): step 6's is left.
  const Kill kills[] = {{"7:100", 0, 2}, {"9:rename", 1, 1}};
  bool first = true;
  for (const Kill& k : kills) {
    const std::string env = std::string("QLOSS_TEST_CRASH=") + k.crash;
    const Ran r = first ? run_qloss(train_flags(data, cut) + " --checkpoint-every 0", env)
                        : run_qloss("train --threads 1 --resume " + cut, env);  // config.json keeps the setting
    CHECK_MESSAGE(r.code == 128 + SIGKILL, k.crash, "\n", r.output);
    const auto meta = load_safetensors(cut + "/last.safetensors").metadata;
    CHECK_MESSAGE(std::stoll(meta.at("epoch")) == k.epoch, k.crash);
    CHECK_MESSAGE(std::stoll(meta.at("position")) == k.position, k.crash);
    first = false;
  }
  const Ran done = run_qloss("train --threads 1 --resume " + cut + " --checkpoint-every off");
  REQUIRE_MESSAGE(done.code == 0, done.output);
  CHECK(bytes_of(cut + "/metrics.csv") == bytes_of(whole + "/metrics.csv"));
  CHECK(bytes_of(cut + "/last.safetensors") == bytes_of(whole + "/last.safetensors"));
  CHECK(bytes_of(cut + "/config.json").find("\"checkpoint_every\": \"off\"") != std::string::npos);
}

// The signal at a known moment (QLOSS_TEST_CRASH=K:B:SIG sends it during the K-th atomic write):
// with --checkpoint-every 0, write 6 is the checkpoint after step 2 (the writes as above). Step 3
// still runs, and what is saved after it is what a stop there by --stop-after-steps saves, byte for
// byte: a signal in the middle of a checkpoint's write neither spoils it nor moves the stop.
TEST_CASE("preemption: SIGTERM or SIGUSR1 during a checkpoint write stops after the next step, and resumes bit-identical") {
  const std::string data = tiny_dataset("preempt_known"), base = temp_dir("preempt_known");
  const std::string whole = base + "/whole", stopped = base + "/stopped";
  REQUIRE(run_qloss(train_flags(data, whole)).code == 0);
  REQUIRE(run_qloss(train_flags(data, stopped) + " --stop-after-steps 3").code == 130);
  for (const auto& [crash, signal] : {std::pair{"6:100:TERM", SIGTERM}, std::pair{"6:rename:USR1", SIGUSR1}}) {
    CAPTURE(crash);
    const std::string run = base + "/" + std::to_string(signal);
    const Ran r = run_qloss(train_flags(data, run) + " --checkpoint-every 0", std::string("QLOSS_TEST_CRASH=") + crash);
    INFO(r.output);
    REQUIRE(r.code == 128 + signal);
    CHECK(bytes_of(run + "/last.safetensors") == bytes_of(stopped + "/last.safetensors"));
    REQUIRE(run_qloss("train --threads 1 --resume " + run).code == 0);
    CHECK(bytes_of(run + "/metrics.csv") == bytes_of(whole + "/metrics.csv"));
    CHECK(bytes_of(run + "/last.safetensors") == bytes_of(whole + "/last.safetensors"));
  }
}

// SIGTERM (kill, scancel, docker stop) and SIGUSR1 (Slurm's --signal), sent from outside once
// epoch 1 is in metrics.csv, to a run of 1000 epochs, land at a moment not known: the step in
// flight finishes, last.safetensors is saved (the bytes a stop after that step by
// --stop-after-steps saves), the exit code is 128 + the signal with a line saying how to
// continue, and --resume to one epoch past the stop ends with the bytes of a run of that many
// epochs never interrupted.
TEST_CASE("preemption: SIGTERM or SIGUSR1 to qloss train saves, exits 128 + the signal, and resumes bit-identical") {
  const std::string data = tiny_dataset("preempt"), base = temp_dir("preempt");
  for (const auto& [name, signal] : {std::pair{"TERM", SIGTERM}, std::pair{"USR1", SIGUSR1}}) {
    CAPTURE(name);
    const std::string run = base + "/" + name;
    const Ran r = run_shell("exec " + signal_wrapper(name, 2, run) + " " + shell_quoted(QLOSS_BINARY) + " " +
                            train_flags(data, run, 1000));
    INFO(r.output);
    REQUIRE(r.code == 128 + signal);
    CHECK(r.output.find(std::string("SIG") + name + ": saved " + run + "/last.safetensors; continue with: qloss train --resume " +
                        run + "\n") != std::string::npos);
    // Saved after the step in flight: what --stop-after-steps (as Ctrl-C) saves at that step. (A
    // signal during a test pass stops at the next epoch's start, with that epoch's checkpoint.)
    const auto meta = load_safetensors(run + "/last.safetensors").metadata;
    if (meta.at("position") != "0") {
      const std::string same = base + "/stopped_" + name;
      REQUIRE(run_qloss(train_flags(data, same, 1000) + " --stop-after-steps " + meta.at("global_step")).code == 130);
      CHECK(bytes_of(same + "/last.safetensors") == bytes_of(run + "/last.safetensors"));
    }
    const int64_t epochs = checkpoint_epoch(run) + 1;
    REQUIRE(run_qloss("train --threads 1 --resume " + run + " --epochs " + std::to_string(epochs)).code == 0);
    const std::string whole = base + "/whole_" + name;
    REQUIRE(run_qloss(train_flags(data, whole, int(epochs))).code == 0);
    CHECK(bytes_of(run + "/metrics.csv") == bytes_of(whole + "/metrics.csv"));
    CHECK(bytes_of(run + "/last.safetensors") == bytes_of(whole + "/last.safetensors"));
  }
}

TEST_CASE("crash: qloss prep killed mid-sample and run again skips the complete samples, remakes the rest") {
  const std::string base = temp_dir("crash_prep");
  fs::create_directories(base + "/meshes");
  for (int i = 0; i < 4; ++i) {  // four stretched 18-vertex spheres, refined to 30 vertices each
    MatrixX3d V;
    MatrixX3i F;
    small_sphere(V, F);
    V.col(0) *= 1.0 + 0.2 * i;
    write_obj(base + "/meshes/part" + std::to_string(i) + ".obj", V, F);
  }
  const std::string flags = " " + base + "/meshes --vertices 30 --min-vertices 0 --metro-samples 100 --threads 1";
  REQUIRE(run_qloss("prep --out " + base + "/whole" + flags).code == 0);
  const std::string cut = base + "/cut";
  // Writes: 1 and 2 the first two samples, 3 the third (killed 200 bytes in), then the rest.
  const Ran killed = run_qloss("prep --out " + cut + flags, "QLOSS_TEST_CRASH=3:200");
  REQUIRE_MESSAGE(killed.code == 128 + SIGKILL, killed.output);
  std::vector<std::string> samples;
  for (const auto& e : fs::directory_iterator(cut + "/samples"))
    if (e.path().extension() == ".safetensors") samples.push_back(e.path().string());
  REQUIRE(samples.size() == 2);  // and the third as a partial .tmp beside them
  std::ofstream(samples[1], std::ios::binary | std::ios::trunc) << "damaged";  // as a non-atomic writer would leave it
  const Ran again = run_qloss("prep --out " + cut + flags);
  REQUIRE_MESSAGE(again.code == 0, again.output);
  CHECK_MESSAGE(again.output.find("1 skipped") != std::string::npos, again.output);
  CHECK(dataset_files(cut) == dataset_files(base + "/whole"));  // the partial .tmp was rewritten and renamed
}

TEST_CASE("crash: qloss prep of real ABC meshes killed twice, then run again, gives the bytes of one prep") {
  // abc5.stl: 10 components; the ABC website's example model: 3.
  const std::string abc5 = shared_path("data/abc/Schellenberg3__ForgeScan/abc5.stl"),
                    example = shared_path("data/abc/deep-geometry__abc-dataset/00000050_80d90bfdd2e74e709956122a_trimesh_000.stl");
  if (abc5.empty() || example.empty()) return skip("../shared/data/abc not found");
  const std::string base = temp_dir("crash_prep_abc"), flags = " " + abc5 + " " + example + " --threads 1";
  const Ran whole = run_qloss("prep --out " + base + "/whole" + flags);
  REQUIRE_MESSAGE(whole.code == 0, whole.output);
  const std::map<std::string, std::string> expected = dataset_files(base + "/whole");
  REQUIRE(expected.size() >= 2 + 5);  // train.txt, test.txt and the samples
  // Killed 1000 bytes into the third sample written, then (run again) just before the rename of the
  // second sample it writes; the third run completes.
  const std::string cut = base + "/cut";
  for (const char* crash : {"3:1000", "2:rename"}) {
    const Ran killed = run_qloss("prep --out " + cut + flags, std::string("QLOSS_TEST_CRASH=") + crash);
    REQUIRE_MESSAGE(killed.code == 128 + SIGKILL, crash, "\n", killed.output);
  }
  const Ran again = run_qloss("prep --out " + cut + flags);
  REQUIRE_MESSAGE(again.code == 0, again.output);
  CHECK_MESSAGE(again.output.find("3 skipped") != std::string::npos, again.output);
  CHECK(dataset_files(cut) == expected);
}

// The name of the tiny model's first parameter: the one --inject-nan grad|param poisons.
static std::string first_parameter(const TrainConfig& c) {
  return AutoEncoder(c.model).named_parameters().front().first;
}

TEST_CASE("faults: a NaN in a loss, a gradient or a parameter stops training and keeps the last good checkpoint") {
  const std::string data = tiny_dataset("faults"), base = temp_dir("faults");
  TrainConfig one = tiny_config(data, base + "/one_epoch", 1);
  one.epochs = 1;
  fs::create_directories(one.out);
  REQUIRE(run_training(one, false) == 0);
  TrainConfig whole = tiny_config(data, base + "/whole", 1);
  fs::create_directories(whole.out);
  REQUIRE(run_training(whole, false) == 0);

  // 16 shapes an epoch in batches of 3: 5 steps, so step 7 is epoch 2, batch 2.
  const std::string name = first_parameter(one);
  const std::pair<InjectNan, std::string> faults[] = {
      {InjectNan::Loss, "epoch 2, batch 2: the chamfer loss is "},  // nan or inf
      {InjectNan::Grad, "epoch 2, batch 2: the gradient of parameter '" + name + "' is nan at element 0"},
      {InjectNan::Param, "epoch 2, batch 2: parameter or buffer '" + name + "' is nan at element 0"}};
  for (const auto& [fault, message] : faults) {
    TrainConfig c = tiny_config(data, base + "/fault" + std::to_string(int(fault)), 1);
    fs::create_directories(c.out);
    c.inject_nan = fault;
    c.inject_nan_step = 7;
    CHECK_THROWS_WITH_AS(run_training(c, false), doctest::Contains(message.c_str()), Error);
    CHECK(bytes_of(c.out + "/last.safetensors") == bytes_of(one.out + "/last.safetensors"));
    CHECK(bytes_of(c.out + "/metrics.csv") == bytes_of(one.out + "/metrics.csv"));
    c.inject_nan = InjectNan::None;  // the fault gone, the run continues from its last good state
    REQUIRE(run_training(c, true) == 0);
    CHECK(bytes_of(c.out + "/last.safetensors") == bytes_of(whole.out + "/last.safetensors"));
  }
}

TEST_CASE("faults: qloss train --inject-nan exits 1 naming the step, and the first checkpoint stays whole") {
  const std::string data = tiny_dataset("faults_cli"), run = temp_dir("faults_cli") + "/r";
  const Ran r = run_qloss(train_flags(data, run) + " --inject-nan grad@3");
  CHECK_MESSAGE(r.code == 1, r.output);
  CHECK_MESSAGE(r.output.find("qloss train: epoch 1, batch 3: the gradient of parameter '") != std::string::npos,
                r.output);
  check_checkpoints_whole(run, "after the NaN");
  CHECK(fs::exists(run + "/last.safetensors"));
  const Ran bad = run_qloss(train_flags(data, run + "2") + " --inject-nan grad@0");
  CHECK_MESSAGE(bad.code == 2, bad.output);
}

TEST_CASE("usage: a dataset that does not fit the command is a usage error (exit 2)") {
  const std::string data = tiny_dataset("usage"), base = temp_dir("usage_data");
  fs::create_directories(base + "/empty");
  fs::create_directories(base + "/no_samples");
  std::ofstream(base + "/no_samples/train.txt");
  const std::string mixed = tiny_dataset("usage_mixed");
  Sample s = load_sample(sample_path(mixed, "shape1"));
  s.V.conservativeResize(s.V.rows() + 1, 3);  // one vertex more, used by no face
  s.V.row(s.V.rows() - 1) << 0.1, 0.2, 0.3;
  save_sample(sample_path(mixed, "shape1"), s);
  const std::pair<std::string, std::string> cases[] = {
      {"--data " + base + "/empty", "no train.txt"},
      {"--data " + base + "/no_samples", "the train split has 0 samples"},
      {"--data " + data + " --k 18", "samples have 18 vertices, the model's k = 18 needs more than k"},
      {"--data " + mixed, "sample 'shape1' has 19 vertices, expected 18"},
  };
  int n = 0;
  for (const auto& [args, message] : cases) {
    const Ran r = run_qloss("train " + args + " --out " + base + "/run" + std::to_string(n++));
    CHECK_MESSAGE(r.code == 2, args, "\n", r.output);
    CHECK_MESSAGE(r.output.find(message) != std::string::npos, args, "\n", r.output);
    CHECK_MESSAGE(r.output.find("usage: qloss train") != std::string::npos, args, "\n", r.output);
  }
  // eval and reconstruct: a split without samples, a sample too small for the run's k.
  const std::string run = base + "/trained";
  REQUIRE(run_qloss(train_flags(data, run, 1)).code == 0);
  Sample tiny = load_sample(sample_path(data, "shape0"));
  tiny.V.conservativeResize(4, 3);
  tiny.F.resize(0, 3);
  save_sample(base + "/four.safetensors", tiny);
  const Ran no_test = run_qloss("eval --threads 1 " + run + " --data " + base + "/no_samples --split train --out " + base + "/e");
  CHECK_MESSAGE((no_test.code == 2 && no_test.output.find("lists no samples") != std::string::npos), no_test.output);
  const Ran small = run_qloss("reconstruct " + run + " " + base + "/four.safetensors --out " + base + "/rec");
  CHECK_MESSAGE((small.code == 2 && small.output.find("samples have 4 vertices") != std::string::npos), small.output);
  CHECK_FALSE(fs::exists(base + "/rec"));  // refused before anything was written
}

// A source that yields the given mesh.
static PrepSource mesh_source(const std::string& stem, const MatrixX3d& V, const MatrixX3i& F) {
  PrepSource s;
  s.source = stem;
  s.stem = stem;
  s.load = [V, F](MatrixX3d& v, MatrixX3i& f) {
    v = V;
    f = F;
  };
  return s;
}

TEST_CASE("prep: degenerate meshes are dropped with their reason, never made into samples") {
  const std::string out = temp_dir("prep_degenerate");
  MatrixX3d good_V;
  MatrixX3i good_F;
  small_sphere(good_V, good_F);
  MatrixX3d same = MatrixX3d::Constant(10, 3, 0.5);  // all points equal
  MatrixX3i fan(8, 3);
  for (int i = 0; i < 8; ++i) fan.row(i) << i, i + 1, i + 2;
  MatrixX3d sliver(10, 3);  // a zig-zag strip 1e-14 wide: area ~1e-14 for a size of 9
  for (int i = 0; i < 10; ++i) sliver.row(i) << i, (i % 2) * 1e-14, 0.0;
  MatrixX3d line(10, 3);  // collinear: every face has exactly zero area
  for (int i = 0; i < 10; ++i) line.row(i) << i, 0.0, 0.0;
  MatrixX3d tri_V(3, 3);
  tri_V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  MatrixX3i tri_F(1, 3);
  tri_F << 0, 1, 2;
  PrepOptions o;
  o.vertices = 30;
  o.min_vertices = 0;  // only degeneracy drops a component here
  o.metro_samples = 100;
  o.progress = false;
  const PrepResult r = prepare_dataset({mesh_source("good", good_V, good_F), mesh_source("same", same, fan),
                                        mesh_source("sliver", sliver, fan), mesh_source("line", line, fan),
                                        mesh_source("triangle", tri_V, tri_F)},
                                       out, o);
  std::map<std::string, std::string> status;
  for (const PrepRow& row : r.rows) status[row.source] = row.status;
  CHECK(status["good"] == "kept");
  CHECK(status["same"] == "dropped:no-faces");  // welded to one point, every face collapses
  CHECK(status["sliver"] == "dropped:zero-area");
  CHECK(status["line"] == "dropped:no-faces");  // cleaning removes faces of exactly zero area
  CHECK(status["triangle"] == "dropped:fewer-than-4-vertices");
  CHECK(r.train.size() + r.test.size() == 1);
  CHECK(prep_summary(r, {}).find("zero-area") != std::string::npos);
  for (const char* stem : {"same", "sliver", "line", "triangle"})
    CHECK_FALSE(fs::exists(sample_path(out, std::string(stem) + "_c0")));
}

}  // namespace qloss::test
