#!/usr/bin/env bash
# Builds the test suites with sanitizers and runs them (issue 16), as Drake
# and MuJoCo do:
#   asan  AddressSanitizer + LeakSanitizer + UndefinedBehaviorSanitizer over
#         the unit suites of every layer (build-asan/)
#   tsan  ThreadSanitizer over the suites whose threads share snapshots, hubs
#         and queues: the web suites and the export jobs/routes, which start
#         the real server with its sim, render and planner threads (build-tsan/)
# Run it before each stop and keep it clean. CI does not run it: a whole-tree
# sanitizer build takes over an hour here, so only the targets listed below
# (and the jenga executable the export tests spawn) are built.
#
# Usage: scripts/sanitize.sh [asan|tsan|all] [ctest -R regex]
#   e.g. scripts/sanitize.sh asan 'Replay|Fixture'
# Environment:
#   JENGA_SANITIZE_SLOW=1     also build and run the slow suites (SLOW_ASAN below)
#   JENGA_SANITIZE_TARGETS="a_test b_test"  build only these test targets
#                             (instead of the lists below; ctest then runs
#                             only what has been built in that build dir)
#   JENGA_SANITIZE_EXCLUDE=R  also leave out the tests matching R (ctest -E)
#   JENGA_SANITIZE_BUILD=0    do not build: run the tests already built there
#   JENGA_SANITIZE_JOBS=N     build and ctest parallelism (default 2)
#   JENGA_SANITIZE_TIMEOUT=S  ctest per-test timeout in seconds (default 1200)
# Exit status: non-zero if a build fails, a test fails, or any sanitizer
# report was written (the spawned jenga processes' reports included: every
# report goes to build-<kind>/sanitizer-logs/, printed at the end).
#
# Suppressions (scripts/sanitizers/*.supp) are only for libraries we do not
# own (Mesa/llvmpipe behind OSMesa, ...), each with a comment saying why;
# a report in our code is fixed, never suppressed.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SUPP=$ROOT/scripts/sanitizers

MODE=${1:-all}
REGEX=${2:-}
case "$MODE" in asan|tsan|all) ;; *) sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; exit 2 ;; esac
JOBS=${JENGA_SANITIZE_JOBS:-2}
TIMEOUT=${JENGA_SANITIZE_TIMEOUT:-1200}

# the packages the project needs anyway; nothing else is installed
scripts/setup.sh --deps-only

# --- what is built and run ---------------------------------------------------
# target names: jenga_add_test(NAME ...) in tests/*/CMakeLists.txt
ASAN_TARGETS=(
  # robots
  lie_test kinematics_test ik_analytic_test ik_newton_test model_io_test
  arm_model_test geometry_test
  # planners
  arm_spheres_test collision_world_test arm_checker_test arm_checker_avx2_test
  motion_validator_test nearest_neighbors_test rrt_connect_test shortcut_test
  trajectory_test cartesian_test two_arm_test planner_test
  # engine: physics, imaging, render (OSMesa/llvmpipe), vision, video
  scene_def_test world_test arm_rig_test world_state_test ray_pick_test
  sim_script_test contacts_test suction_test
  image_test jpeg_test png_codec_test
  camera_test scene_builder_test default_scene_test pick_test post_aa_test
  renderer_test
  scatter_test segmentation_test silhouette_test evaluation_test
  block_detector_test
  mp4_writer_test video_reader_test yuv_test
  # game
  tower_rules_test session_test game_snapshot_test turn_test replay_test
  arm_motion_test take_test phase_runner_test push_test take_skill_test
  place_test camera_perception_test ik_report_test
  # web
  server_test openapi_test fuzz_test lab_test api_test game_routes_test
  hub_test render_wait_test
  # export (cmd_export, export_jobs and export_routes spawn jenga)
  session_export_test cmd_export_test export_jobs_test export_routes_test
)
# slow under ASan (whole recorded games replayed, whole towers built; the
# single turns of turn_test already take 1-3 minutes each under ASan+UBSan):
# only with JENGA_SANITIZE_SLOW=1
SLOW_ASAN=(fixtures_test build_test)
TSAN_TARGETS=(
  server_test api_test lab_test fuzz_test openapi_test game_routes_test
  hub_test render_wait_test
  export_jobs_test export_routes_test
)
if [[ "${JENGA_SANITIZE_SLOW:-0}" == 1 ]]; then ASAN_TARGETS+=("${SLOW_ASAN[@]}"); fi
if [[ -n "${JENGA_SANITIZE_TARGETS:-}" ]]; then
  read -r -a ASAN_TARGETS <<<"$JENGA_SANITIZE_TARGETS"
  TSAN_TARGETS=("${ASAN_TARGETS[@]}")
fi

# --- sanitizer run-time options ----------------------------------------------
# (set for the build too: gtest_discover_tests runs every test binary)
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=0:print_suppressions=0"
export LSAN_OPTIONS="suppressions=$SUPP/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$SUPP/ubsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:exitcode=66:second_deadlock_stack=1:history_size=3:suppressions=$SUPP/tsan.supp:print_suppressions=0"
# the llvmpipe rasterizer's thread count (Mesa's own default is one per core)
export LP_NUM_THREADS=${LP_NUM_THREADS:-2}

export CCACHE_BASEDIR=/work
LINKER=()
command -v ld.lld >/dev/null && LINKER=(-fuse-ld=lld)

status=0
summary=()

# build_and_test KIND "SANITIZE FLAGS" TARGET...
build_and_test() {
  local kind=$1 flags=$2; shift 2
  local dir=$ROOT/build-$kind logs
  logs=$dir/sanitizer-logs
  local t0 t1 t2
  t0=$(date +%s)
  echo "=== $kind: configure $dir ($flags)"
  cmake -S "$ROOT" -B "$dir" -G Ninja \
    -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
    -DCMAKE_CXX_FLAGS="$flags -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="$flags ${LINKER[*]}" \
    -DCMAKE_SHARED_LINKER_FLAGS="$flags ${LINKER[*]}" \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
    -DJENGA_BUILD_TESTS=ON -DJENGA_BUILD_BENCH=OFF >/dev/null
  echo "=== $kind: build jenga and $# test targets"
  if [[ "${JENGA_SANITIZE_BUILD:-1}" == 0 ]]; then
    echo "(JENGA_SANITIZE_BUILD=0: not building)"
  elif ! nice -n 15 cmake --build "$dir" -j"$JOBS" --target jenga "$@"; then
    summary+=("$kind: BUILD FAILED"); status=1; return
  fi
  t1=$(date +%s)
  rm -rf "$logs"; mkdir -p "$logs"
  # every report (the spawned jenga's too) lands in a file named after the
  # executable and pid, besides failing the process that made it
  local asan=$ASAN_OPTIONS ubsan=$UBSAN_OPTIONS tsan=$TSAN_OPTIONS
  export ASAN_OPTIONS="$ASAN_OPTIONS:log_path=$logs/asan:log_exe_name=1"
  export UBSAN_OPTIONS="$UBSAN_OPTIONS:log_path=$logs/ubsan:log_exe_name=1"
  export TSAN_OPTIONS="$TSAN_OPTIONS:log_path=$logs/tsan:log_exe_name=1"
  local ctest_args=(--test-dir "$dir" --output-on-failure -j"$JOBS" --timeout "$TIMEOUT"
                    -L unit -E "_NOT_BUILT\$${JENGA_SANITIZE_EXCLUDE:+|$JENGA_SANITIZE_EXCLUDE}")
  [[ -n "$REGEX" ]] && ctest_args+=(-R "$REGEX")
  echo "=== $kind: ctest ${ctest_args[*]}"
  local rc
  set +e
  # not niced: several suites time the server's threads (stop within a
  # second, a turn under way while they look), and the builds are the load
  ctest "${ctest_args[@]}" 2>&1 | tee "$dir/ctest.log"
  rc=${PIPESTATUS[0]}
  set -e
  export ASAN_OPTIONS=$asan UBSAN_OPTIONS=$ubsan TSAN_OPTIONS=$tsan
  t2=$(date +%s)
  local reports
  reports=$(find "$logs" -type f | sort)
  if [[ -n "$reports" ]]; then
    echo "=== $kind: sanitizer reports"
    local f
    for f in $reports; do echo "--- $f"; cat "$f"; done
  fi
  # UBSan beside ASan (GCC 12) prints to stderr whatever log_path says: its
  # reports are in the tests' output (and fail them: halt_on_error)
  if grep -q -E 'runtime error:|SUMMARY: UndefinedBehaviorSanitizer' "$dir/ctest.log"; then
    echo "=== $kind: UndefinedBehaviorSanitizer reports in $dir/ctest.log:"
    grep -E 'runtime error:' "$dir/ctest.log" | sort | uniq -c
    status=1
  fi
  local line
  line=$(grep -E 'tests passed, [0-9]+ tests failed' "$dir/ctest.log" | tail -1 || true)
  summary+=("$kind: ${line:-no tests ran}; $(echo "$reports" | grep -c . || true) sanitizer report file(s); build $((t1 - t0)) s, tests $((t2 - t1)) s")
  if ((rc != 0)) || [[ -n "$reports" ]]; then status=1; fi
}

if [[ "$MODE" == asan || "$MODE" == all ]]; then
  build_and_test asan "-fsanitize=address,undefined" "${ASAN_TARGETS[@]}"
fi
if [[ "$MODE" == tsan || "$MODE" == all ]]; then
  build_and_test tsan "-fsanitize=thread" "${TSAN_TARGETS[@]}"
fi

echo "=== summary"
printf '%s\n' "${summary[@]}"
exit $status
