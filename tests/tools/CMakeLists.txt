# The qloss command as a user runs it: exit codes, messages, the static binary. Paths inside
# `sh -c` are single-quoted: the checkout's path may hold a space (.ci/run checks one that does).
add_test(NAME "qloss: --help exits 0" COMMAND qloss --help)
set_tests_properties("qloss: --help exits 0" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss")
add_test(NAME "qloss: --version prints the version" COMMAND qloss --version)
set_tests_properties("qloss: --version prints the version" PROPERTIES PASS_REGULAR_EXPRESSION "^qloss ${PROJECT_VERSION}")
foreach(args "--bogus" "frobnicate" "")
  add_test(NAME "qloss: '${args}' is a usage error (exit 2)"
           COMMAND sh -c "'$<TARGET_FILE:qloss>' ${args} 2>&1; test $? -eq 2")
  set_tests_properties("qloss: '${args}' is a usage error (exit 2)" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss")
endforeach()
if(QLOSS_STATIC)
  add_test(NAME "qloss: the binary is statically linked" COMMAND file -L $<TARGET_FILE:qloss>)
  set_tests_properties("qloss: the binary is statically linked" PROPERTIES PASS_REGULAR_EXPRESSION "statically linked")
endif()

qloss_add_test(test_train LIBS qloss_tools SOURCES test_train.cpp)
qloss_add_test(test_train_options LIBS qloss_tools SOURCES test_train_options.cpp)
# The plain and the fast tier compute one model (core/kernels.h).
qloss_add_test(test_tiers LIBS qloss_tools SOURCES test_tiers.cpp)
qloss_add_test(test_render LIBS qloss_tools SOURCES test_render.cpp)
qloss_add_test(test_evaluate LIBS qloss_tools SOURCES test_evaluate.cpp)
# qloss eval against ABC's sharp-curve annotations (a real one when ../shared has it).
qloss_add_test(test_annotated_eval LIBS qloss_tools SOURCES test_annotated_eval.cpp)

# qloss prep: the pipeline in-process, then the command's usage errors and a failing named file.
qloss_add_test(test_prep LIBS qloss_tools SOURCES test_prep.cpp)
foreach(args "" "--out x" "a.obj --synthetic 3 --out x" "--synthetic 0 --out x" "a.obj --out x --vertices 2")
  set(prep_test "qloss prep: '${args}' is a usage error (exit 2)")
  add_test(NAME "${prep_test}" COMMAND sh -c "'$<TARGET_FILE:qloss>' prep ${args} 2>&1; test $? -eq 2")
  set_tests_properties("${prep_test}" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss prep")
endforeach()
set(prep_test "qloss prep: a missing named file fails (exit 1) and is named")
add_test(NAME "${prep_test}" COMMAND sh -c "'$<TARGET_FILE:qloss>' prep no-such-mesh.obj --out prep_missing 2>&1; test $? -eq 1")
set_tests_properties("${prep_test}" PROPERTIES PASS_REGULAR_EXPRESSION "failed: no-such-mesh.obj")
# qloss render: a usage error exits 2, a missing metrics.csv exits 1 naming the file.
add_test(NAME "qloss render: no mode is a usage error (exit 2)"
         COMMAND sh -c "'$<TARGET_FILE:qloss>' render --out x.png 2>&1; test $? -eq 2")
set_tests_properties("qloss render: no mode is a usage error (exit 2)" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss render")
add_test(NAME "qloss render: a missing metrics.csv fails (exit 1)"
         COMMAND sh -c "'$<TARGET_FILE:qloss>' render --curves no_such_metrics.csv --out x.png 2>&1; test $? -eq 1")
set_tests_properties("qloss render: a missing metrics.csv fails (exit 1)" PROPERTIES PASS_REGULAR_EXPRESSION "no_such_metrics.csv")
# qloss bench: a tiny training-step run in-process (JSON keys, stages, FLOP counts), the command
# itself writing its JSON, and its usage errors.
qloss_add_test(test_bench LIBS qloss_tools SOURCES test_bench.cpp)
set(bench_test "qloss bench: a tiny lite run exits 0 and writes its JSON")
add_test(NAME "${bench_test}"
         COMMAND sh -c "'$<TARGET_FILE:qloss>' bench --preset lite --batch 2 --points 256 --steps 1 --warmup 0 --threads 1 --json bench_cli.json && grep -q '\"stages_s\"' bench_cli.json && grep -q '\"median_s\"' bench_cli.json")
set_tests_properties("${bench_test}" PROPERTIES PASS_REGULAR_EXPRESSION "stage of the median step")
# --ops: the backward split by op, each op's gradient its own stage.
set(bench_test "qloss bench: --ops times each op's backward as its own stage")
add_test(NAME "${bench_test}"
         COMMAND qloss bench --preset lite --batch 2 --points 256 --steps 1 --warmup 0 --threads 1 --ops)
set_tests_properties("${bench_test}" PROPERTIES PASS_REGULAR_EXPRESSION "backward: edge_conv +[0-9.]+ ")
foreach(args "--batch 0" "--batch 1" "--points 10" "--preset huge" "--steps 0" "--warmup -1" "--reps 3" "--chamfer --steps 2")
  set(bench_test "qloss bench: '${args}' is a usage error (exit 2)")
  add_test(NAME "${bench_test}" COMMAND sh -c "'$<TARGET_FILE:qloss>' bench ${args} 2>&1; test $? -eq 2")
  set_tests_properties("${bench_test}" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss bench")
endforeach()
add_test(NAME "qloss bench: --help says what is timed and how to compare" COMMAND qloss bench --help)
set_tests_properties("qloss bench: --help says what is timed and how to compare" PROPERTIES
                     PASS_REGULAR_EXPRESSION "run_baseline.sh 2 bench_step.py --batch 4")

# Robustness (issue #6): qloss train / prep killed with SIGKILL and resumed, NaN faults, degenerate
# meshes, datasets that do not fit (tests/tools/test_robustness.cpp runs the qloss binary).
qloss_add_test(test_robustness LIBS qloss_tools SOURCES test_robustness.cpp)
target_compile_definitions(test_robustness PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_robustness qloss)

# qloss reconstruct on mesh files prepared on the fly (tests/tools/test_reconstruct.cpp runs the binary).
qloss_add_test(test_reconstruct LIBS qloss_tools SOURCES test_reconstruct.cpp)
target_compile_definitions(test_reconstruct PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_reconstruct qloss)
# qloss export and the commands that take its model folder; train --init-from (runs the binary).
qloss_add_test(test_export LIBS qloss_tools SOURCES test_export.cpp)
target_compile_definitions(test_export PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_export qloss)
# data/models/lite reproduces its recorded evaluation (runs the binary).
qloss_add_test(test_shipped_model LIBS qloss_tools SOURCES test_shipped_model.cpp)
target_compile_definitions(test_shipped_model PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_shipped_model qloss)

# Input validation of every command: exit code 2, a one-line error naming the problem, then the
# usage line (expect_usage.sh). qloss_usage_test(COMMAND "ARGS" "MESSAGE").
function(qloss_usage_test cmd args message)
  separate_arguments(arg_list UNIX_COMMAND "${args}")
  add_test(NAME "qloss ${cmd} ${args}: usage error '${message}'"
           COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/expect_usage.sh" ${cmd} "${message}" $<TARGET_FILE:qloss> ${arg_list})
endfunction()
qloss_usage_test(train "" "--data DIR is required")
qloss_usage_test(train "--bogus" "unknown option '--bogus'")
qloss_usage_test(train "--data d --bogus 3" "unknown option '--bogus'")
qloss_usage_test(train "--data d --time-budget 5x" "--time-budget must be like 90s, 6m or 1h30m, got '5x'")
qloss_usage_test(train "--data d --time-budget 0s" "--time-budget must be between 1s and 1e9 s")
qloss_usage_test(train "--data d --lr-step 120%" "--lr-step P% needs 0 < P <= 100, got '120%'")
qloss_usage_test(train "--data" "option --data needs a value")
qloss_usage_test(train "--data d --epochs" "option --epochs needs a value")
qloss_usage_test(train "--data d --encoder-points 5 --k 10" "--encoder-points (5) must exceed k (10)")
qloss_usage_test(train "--data d --bn-stats precise" "--bn-stats must be ema or recompute")
qloss_usage_test(train "--data d --batch 0" "--batch must be in [2, 100000], got 0")
qloss_usage_test(train "--data d --batch 1" "--batch must be in [2, 100000], got 1")
qloss_usage_test(train "--data d --epochs -1" "--epochs must be in [0, 1000000], got -1")
qloss_usage_test(train "--data d --epochs 1.5" "--epochs must be a whole number, got '1.5'")
qloss_usage_test(train "--data d --lr 0" "--lr must be in [1e-12, 10], got 0")
qloss_usage_test(train "--data d --lr -0.1" "--lr must be in [1e-12, 10], got -0.1")
qloss_usage_test(train "--data d --lr nan" "--lr must be a number, got 'nan'")
qloss_usage_test(train "--data d --k 0" "--k must be in [1, 1000], got 0")
qloss_usage_test(train "--data d --latent 1" "--latent must be in [2, 65536], got 1")
qloss_usage_test(train "--data d --patches 3 --points 10" "--points (10) must be a multiple of --patches (3)")
qloss_usage_test(train "--data d --lr-step 0" "--lr-step must be in [1, 1000000], got 0")
qloss_usage_test(train "--data d --lr-decay 1.5" "--lr-decay must be in [0, 1], got 1.5")
qloss_usage_test(train "--data d --weight-decay -1" "--weight-decay must be in [0, 10], got -1")
qloss_usage_test(train "--data d --seed -1" "--seed must be in [0, ")
qloss_usage_test(train "--data d --threads 0" "--threads must be in [1, 1024], got 0")
qloss_usage_test(train "--data d --preset huge" "--preset must be lite or paper, got 'huge'")
qloss_usage_test(train "--data d --normals angle" "--normals must be area or uniform, got 'angle'")
qloss_usage_test(train "--data d --l1-reduction sum" "--l1-reduction must be same or mean, got 'sum'")
qloss_usage_test(train "--data d --augment yes" "unexpected argument 'yes'")
qloss_usage_test(train "--data d --inject-nan nan@1" "--inject-nan must be loss@STEP, grad@STEP or param@STEP")
qloss_usage_test(train "--resume" "option --resume needs a value")
qloss_usage_test(train "--resume r --batch 4" "unknown option '--batch' (with --resume only --epochs, --threads and --checkpoint-every")
qloss_usage_test(train "--data d --checkpoint-every 10x" "--checkpoint-every must be like 90s, 6m or 1h30m, got '10x'")
qloss_usage_test(train "--data d --checkpoint-every -5m" "--checkpoint-every must be like 90s, 6m or 1h30m, got '-5m'")
qloss_usage_test(train "--resume r --checkpoint-every never" "--checkpoint-every must be like 90s, 6m or 1h30m, got 'never'")
qloss_usage_test(eval "" "give one run folder or checkpoint")
qloss_usage_test(eval "--bogus" "unknown option '--bogus'")
qloss_usage_test(eval "a b" "give one run folder or checkpoint")
qloss_usage_test(eval "r --split val" "--split must be test, train or all")
qloss_usage_test(eval "r --annotated yes" "give one run folder or checkpoint")
qloss_usage_test(eval "r --threads 0" "--threads must be in [1, 1024], got 0")
qloss_usage_test(eval "r --data" "option --data needs a value")
qloss_usage_test(eval "r --sharp-angle 200" "--sharp-angle must be in [0.01, 180], got 200")
qloss_usage_test(reconstruct "" "give a run folder or checkpoint and at least one sample")
qloss_usage_test(reconstruct "--bogus" "unknown option '--bogus'")
qloss_usage_test(reconstruct "r s.safetensors" "--out DIR is required")
qloss_usage_test(reconstruct "r s.safetensors --out" "option --out needs a value")
qloss_usage_test(reconstruct "r m.obj --out d --components some" "--components must be largest or all")
qloss_usage_test(reconstruct "r m.obj --out d --vertices 3" "--vertices must be in [4, 16777216], got 3")
qloss_usage_test(prep "--bogus --synthetic 3 --out x" "unknown option '--bogus'")
qloss_usage_test(prep "--synthetic 3 --out" "option --out needs a value")
qloss_usage_test(prep "--synthetic -1 --out x" "--synthetic must be in [1, 1000000], got -1")
qloss_usage_test(prep "--synthetic 3 --out x --vertices 3" "--vertices must be in [4, 16777216], got 3")
qloss_usage_test(prep "--synthetic 3 --out x --min-vertices -1" "--min-vertices must be in [0, ")
qloss_usage_test(prep "--synthetic 3 --out x --test-fraction 1.5" "--test-fraction must be in [0, 1], got 1.5")
qloss_usage_test(prep "--synthetic 3 --out x --metro-samples 0" "--metro-samples must be in [1, 16777216], got 0")
qloss_usage_test(prep "--synthetic 3 --out x --seed -2" "--seed must be in [0, ")
qloss_usage_test(prep "--synthetic 3 --out x --threads 0" "--threads must be in [1, 1024], got 0")
qloss_usage_test(prep "--synthetic 3 --out x --max-memory 5x" "--max-memory must be like 512M or 8G, got '5x'")
qloss_usage_test(prep "--synthetic 3 --out x --max-memory -1G" "--max-memory must be like 512M or 8G, got '-1G'")
qloss_usage_test(render "--bogus --out x.png" "unknown option '--bogus'")
qloss_usage_test(render "--curves" "option --curves needs a value")
qloss_usage_test(render "--curves m.csv" "--out PNG is required")
qloss_usage_test(render "--curves m.csv --out x.png --bogus" "unknown option '--bogus'")
qloss_usage_test(render "--curves m.csv --mesh b.obj --out x.png" "give one of --curves METRICS_CSV or --mesh MESH")
qloss_usage_test(render "--mesh m.obj --out x.png --patch-count -1" "--patch-count must be in [0, 1048576], got -1")
qloss_usage_test(render "--mesh m.obj --out x.png --patch-count 3" "--patch-count needs --points")
qloss_usage_test(render "--mesh m.obj --out x.png --no-normalize extra" "unexpected argument 'extra'")
qloss_usage_test(render "--mesh m.obj --out x.png --sharp" "--sharp needs --points")
qloss_usage_test(render "--mesh m.obj --points p.ply --patches q.obj --sharp --out x.png" "--sharp draws no --patches")
qloss_usage_test(render "--mesh m.obj --points p.ply --sharp --sharp-angle 0 --out x.png" "--sharp-angle must be in [0.01, 180], got 0")
qloss_usage_test(bench "--bogus" "unknown option '--bogus'")
qloss_usage_test(bench "--chamfer --threads 0" "--threads must be in [1, 1024], got 0")

# qloss experiment table1 (issue #12): the --quick variant end to end, and interrupted + continued.
qloss_add_test(test_experiment LIBS qloss_tools SOURCES test_experiment.cpp)
target_compile_definitions(test_experiment PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_experiment qloss)
qloss_usage_test(experiment "" "which experiment? (table1, summary)")
qloss_usage_test(experiment "table2 --quick --out x" "unknown experiment 'table2' (table1, summary)")
qloss_usage_test(experiment "table1 --out x" "--data DIR is required")
qloss_usage_test(experiment "table1 --quick" "--out DIR is required")
qloss_usage_test(experiment "table1 --quick --data d --out x" "give --data or --quick, not both")
qloss_usage_test(experiment "table1 --quick --out x --rows chamfer,nope" "--rows: unknown row 'nope'")
qloss_usage_test(experiment "table1 --quick --out x --rows chamfer,chamfer" "--rows: 'chamfer' given twice")
qloss_usage_test(experiment "table1 --data d --out x --epochs 0" "--epochs must be in [1, 1000000], got 0")
qloss_usage_test(experiment "table1 --data d --out x --preset huge" "--preset must be lite or paper, got 'huge'")
# qloss experiment summary (issue #28): its statistics, the whole summary in-process on small seed
# folders the test writes and the folders it refuses, then its usage errors.
qloss_add_test(test_summary LIBS qloss_experiment SOURCES test_summary.cpp)
qloss_usage_test(experiment "summary --out x" "summary: give the seed folders")
qloss_usage_test(experiment "summary seed1 seed2" "summary: --out DIR is required")
qloss_usage_test(experiment "summary no_such_seed --out x" "no_such_seed is not a finished qloss experiment table1 folder")
qloss_usage_test(experiment "summary seed1 --out x --seed 1" "unknown option '--seed'")

# Reliability (issue #18): a full disk (file-size limit, a small tmpfs), two writers on one folder,
# split names that are paths, folders that cannot be written or read (tests/tools/test_reliability.cpp
# runs the qloss binary), and a soak run that must not leak memory or file descriptors.
qloss_add_test(test_reliability LIBS qloss_tools SOURCES test_reliability.cpp)
target_compile_definitions(test_reliability PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_reliability qloss)
qloss_add_test(test_soak LIBS qloss_tools SOURCES test_soak.cpp)
# Bounded memory in prep (issue #30): a mesh that cannot fit is refused before it is read, under
# RLIMIT_AS (skipped in the AddressSanitizer build) and under --max-memory.
qloss_add_test(test_prep_memory LIBS qloss_tools SOURCES test_prep_memory.cpp)
target_compile_definitions(test_prep_memory PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_prep_memory qloss)
# A real-data test without ../shared must be reported as skipped: its executable exits 77.
add_test(NAME "tests: a real-data test without ../shared exits 77 (ctest: skipped)"
         COMMAND sh -c "QLOSS_SHARED=/nonexistent '$<TARGET_FILE:test_prep>' '-tc=prep: the paper*'; test $? -eq 77")

# Using the embedding (issue #16): qloss embed, nearest, interpolate and render --embedding, run on
# a model trained in the test; their --help and usage errors.
qloss_add_test(test_embed LIBS qloss_tools SOURCES test_embed.cpp)
target_compile_definitions(test_embed PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_embed qloss)
foreach(cmd embed nearest interpolate)
  add_test(NAME "qloss ${cmd}: --help exits 0" COMMAND qloss ${cmd} --help)
  set_tests_properties("qloss ${cmd}: --help exits 0" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss ${cmd}")
endforeach()
qloss_usage_test(embed "" "give one run folder or checkpoint")
qloss_usage_test(embed "r" "--out FILE is required")
qloss_usage_test(embed "r --out e.safetensors --bogus" "unknown option '--bogus'")
qloss_usage_test(embed "r --out e.safetensors --split val" "--split must be all, train or test")
qloss_usage_test(embed "r --out e.safetensors --split test --report" "--report needs --split all")
qloss_usage_test(nearest "r" "give a run folder or checkpoint and one query")
qloss_usage_test(nearest "r q.obj --k 0" "--k must be in [1, 1000], got 0")
qloss_usage_test(nearest "r q.obj --data d --embeddings e.safetensors" "give --data DIR or --embeddings FILE, not both")
qloss_usage_test(interpolate "r a.obj" "give a run folder or checkpoint and two shapes A and B")
qloss_usage_test(interpolate "r a.obj b.obj" "--out DIR is required")
qloss_usage_test(interpolate "r a.obj b.obj --out d --steps 1" "--steps must be in [2, 1000], got 1")
qloss_usage_test(render "--embedding e.safetensors" "--out PNG is required")
qloss_usage_test(render "--embedding e.safetensors --mesh m.obj --out x.png" "or --embedding FILE")

# qloss-mpi (issue #17): data-parallel training under mpirun, on loopback (tests/tools/test_mpi.cpp).
if(TARGET qloss-mpi)
  qloss_add_test(test_mpi LIBS qloss_tools SOURCES test_mpi.cpp)
  target_compile_definitions(test_mpi PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>"
                             QLOSS_MPI_BINARY="$<TARGET_FILE:qloss-mpi>" QLOSS_MPIRUN="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_mpi qloss qloss-mpi)
  add_test(NAME "qloss-mpi: --help exits 0" COMMAND qloss-mpi --help)
  set_tests_properties("qloss-mpi: --help exits 0" PROPERTIES PASS_REGULAR_EXPRESSION "mpirun -n R qloss-mpi train")
  add_executable(mpi_sum_check mpi_sum_check.cpp)  # its own main: each rank is a process
  target_link_libraries(mpi_sum_check PRIVATE qloss_mpi_comm)
  foreach(ranks 2 3 4 6)
    set(mpi_test "qloss-mpi: a sum across ${ranks} ranks is the tree sum on every rank")
    add_test(NAME "${mpi_test}" COMMAND sh -c "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 '${MPIEXEC_EXECUTABLE}' --oversubscribe -n ${ranks} '$<TARGET_FILE:mpi_sum_check>'")
    set_tests_properties("${mpi_test}" PROPERTIES PASS_REGULAR_EXPRESSION "the tree sum on all ${ranks} ranks")
  endforeach()
  set(mpi_test "qloss-mpi: bench on 2 ranks reports communication time and bytes")
  add_test(NAME "${mpi_test}"
           COMMAND sh -c "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 '${MPIEXEC_EXECUTABLE}' --oversubscribe -n 2 '$<TARGET_FILE:qloss-mpi>' bench --preset lite --batch 2 --points 256 --steps 1 --warmup 0 --threads 1 --mesh part")
  set_tests_properties("${mpi_test}" PROPERTIES PASS_REGULAR_EXPRESSION "comm +[0-9.]+ s of the median step in [0-9]+ deterministic sums")
else()
  add_test(NAME "qloss-mpi: skipped: qloss-mpi not built"
           COMMAND sh -c "echo 'skipped: qloss-mpi not built (QLOSS_MPI=OFF, the sanitizer build, or no MPI: apt-get install libopenmpi-dev openmpi-bin)'; exit 77")
  set_tests_properties("qloss-mpi: skipped: qloss-mpi not built" PROPERTIES SKIP_RETURN_CODE 77)
endif()

# qloss report (issue #31): its pieces in-process, then pages of a run and of an experiment opened in
# headless Chromium (skipped, exit 77, where chromium is not installed; tools/install_deps.sh installs it).
qloss_add_test(test_report LIBS qloss_tools SOURCES test_report.cpp)
target_compile_definitions(test_report PRIVATE QLOSS_BINARY="$<TARGET_FILE:qloss>")
add_dependencies(test_report qloss)
add_test(NAME "qloss report: --help exits 0" COMMAND qloss report --help)
set_tests_properties("qloss report: --help exits 0" PROPERTIES PASS_REGULAR_EXPRESSION "usage: qloss report")
qloss_usage_test(report "" "give one run, model or experiment folder")
qloss_usage_test(report "a b" "give one run, model or experiment folder")
qloss_usage_test(report "r --bogus" "unknown option '--bogus'")
qloss_usage_test(report "r --shapes -1" "--shapes must be in [0, 8], got -1")
qloss_usage_test(report "r --shapes 9" "--shapes must be in [0, 8], got 9")
qloss_usage_test(report "r --sharp-angle 0" "--sharp-angle must be in [0.01, 180], got 0")
qloss_usage_test(report "r --compare a,,b" "--compare: empty folder name in 'a,,b'")
add_test(NAME "qloss report: a missing run folder fails (exit 1) and is named"
         COMMAND sh -c "'$<TARGET_FILE:qloss>' report no_such_run 2>&1; test $? -eq 1")
set_tests_properties("qloss report: a missing run folder fails (exit 1) and is named" PROPERTIES PASS_REGULAR_EXPRESSION "no_such_run")
# Without chromium the browser cases report skipped (exit 77), never passed.
add_test(NAME "tests: the report's browser test without chromium exits 77 (ctest: skipped)"
         COMMAND sh -c "PATH=/nonexistent QLOSS_CHROMIUM= '$<TARGET_FILE:test_report>' '-tc=report: a run*'; test $? -eq 77")
