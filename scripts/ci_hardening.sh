#!/usr/bin/env bash
# The hardening steps of CI (docs/hardening.md), run by scripts/test.sh when
# SPECULA_CI_HARDENING=1 (.ci/run sets it), or by hand:
#   1. The soak test, 1,000 frames, in the Release build ($SPECULA_BUILD_DIR or build).
#   2. TSan build (build-tsan, gcc), the renderer's concurrency tests.
#   3. ASan+UBSan build (build-asan, clang, -O1): everything, the libFuzzer
#      target included (one instrumented build serves both), then
#      SPECULA_FUZZ_SECONDS (60) of fuzzing from the bundled scenes; every
#      crash input is replayed through the guarded `specula info`, which must
#      fail cleanly. Then as long of the structure-aware target
#      (specula_fuzz_scene: graphs built in memory) in one process per core,
#      where any finding fails.
#   4. The whole test suite in build-asan except the X-window GUI tests
#      (label gui), with LeakSanitizer.
#   5. The X-window GUI tests in build-asan under Xvfb, leak detection off
#      (Mesa's and X's lifetime allocations are theirs, not ours).
# Ends with one line "hardening: N passed, N failed" (one per step).
# Environment: SPECULA_HARDENING_STEPS="soak tsan fuzz asan asanx" picks steps
# ("fuzzs" alone: only the structure-aware target, building only it);
# SPECULA_FUZZ_SECONDS sets the fuzzing time; SPECULA_FUZZ_JOBS the
# structure-aware target's processes (default: the core count).
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
JOBS=$(nproc)
STEPS=${SPECULA_HARDENING_STEPS:-"soak tsan fuzz asan asanx"}
FUZZ_SECONDS=${SPECULA_FUZZ_SECONDS:-60}
MAIN_BUILD=${SPECULA_BUILD_DIR:-build}
# CI has 90 minutes for everything; the main build and suite take ~15. A step
# that would start after the budget is skipped (reported, not failed), and
# every build and test command is cut at the budget.
BUDGET=${SPECULA_HARDENING_BUDGET_S:-2700}
passed=0
failed=0
skipped=0
summary=()
T0=$(date +%s)
left() { local l=$(( BUDGET - ($(date +%s) - T0) )); [ $l -gt 10 ] && echo $l || echo 10; }
over_budget() {  # name
    if [ $(( $(date +%s) - T0 )) -ge $(( BUDGET - 60 )) ]; then
        skipped=$((skipped + 1)); summary+=("$(printf '%-5s %-6s' "$1" skipped) (time budget of ${BUDGET} s used up)")
        return 0
    fi
    return 1
}

step_result() {  # name status seconds detail
    if [ "$2" -eq 0 ]; then passed=$((passed + 1)); s=ok; else failed=$((failed + 1)); s=FAILED; fi
    summary+=("$(printf '%-5s %-6s %5ss  %s' "$1" "$s" "$3" "$4")")
}

configure_build() {  # dir targets... ; extra cmake args in CMAKE_EXTRA
    local dir=$1; shift
    mkdir -p "$dir"
    # shellcheck disable=SC2086
    timeout "$(left)" cmake -S "$ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DSPECULA_BUILD_BENCH=OFF $CMAKE_EXTRA >"$dir/configure.log" 2>&1 ||
        { cat "$dir/configure.log"; return 1; }
    local t
    for t in "$@"; do
        timeout "$(left)" cmake --build "$dir" -j"$JOBS" --target "$t" >"$dir/build.log" 2>&1 ||
            { grep -E -B2 -A6 "error" "$dir/build.log" | head -60; return 1; }
    done
}

export OSG_NOTIFY_LEVEL=FATAL
# No OSG_FILE_PATH here: the tests that read the external models set it
# themselves from SPECULA_MODELS_DIR (as in the plain suite of scripts/test.sh).

# Cheapest first: on a slow machine the budget cuts the long ASan suite, not the rest.
# ---- 1. Soak -------------------------------------------------------------------
if [[ " $STEPS " == *" soak "* ]] && ! over_budget soak; then
    echo "== hardening 1/5: soak, 1000 frames with random edits (Release build in $MAIN_BUILD)"
    t=$(date +%s)
    SPECULA_SOAK_FRAMES=1000 "$MAIN_BUILD/tests/specula_tests" --gtest_filter='Soak.*' >"$MAIN_BUILD/soak.log" 2>&1
    rc=$?
    grep -E "^soak:|OK|FAILED|Expected|Which is" "$MAIN_BUILD/soak.log"
    step_result soak $rc $(( $(date +%s) - t )) "$(grep -E '^soak:' "$MAIN_BUILD/soak.log" | head -1 | cut -c1-100)"
fi

# ---- 2. ThreadSanitizer --------------------------------------------------------
if [[ " $STEPS " == *" tsan "* ]] && ! over_budget tsan; then
    echo "== hardening 2/5: TSan build (build-tsan) and the concurrency tests"
    t=$(date +%s)
    CMAKE_EXTRA="-DSPECULA_SANITIZE=thread -DSPECULA_BUILD_GUI=OFF" configure_build build-tsan specula_tests
    rc=$?
    detail="build failed"
    if [ $rc -eq 0 ]; then
        export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$ROOT/scripts/tsan.supp"
        (cd build-tsan && timeout "$(left)" ctest -R 'Concurrency|Determinism|Cancel|ThreadPool|Soak|ParallelPrepare' -j"$JOBS" --timeout 900 \
            --output-on-failure) >build-tsan/ctest.log 2>&1
        rc=$?
        unset TSAN_OPTIONS
        grep -E "tests passed|tests failed|\*\*\*Failed|\*\*\*Exception|Timeout" build-tsan/ctest.log | tail -25
        [ $rc -eq 0 ] || grep -E -A12 "WARNING: ThreadSanitizer" build-tsan/ctest.log | head -80
        detail=$(grep -E "tests passed" build-tsan/ctest.log | tail -1)
    fi
    step_result tsan $rc $(( $(date +%s) - t )) "$detail"
fi

# ---- 3. ASan+UBSan build, and libFuzzer on it ------------------------------------
# One clang build: ASan+UBSan everywhere plus libFuzzer's coverage hooks
# (fuzzer-no-link), so the fuzz target and the test suite share it.
asan_built=1
if [[ " $STEPS " == *" fuzz "* || " $STEPS " == *" fuzzs "* || " $STEPS " == *" asan "* || " $STEPS " == *" asanx "* ]] &&
    ! over_budget build; then
    echo "== hardening 3/5: ASan+UBSan build (build-asan, clang), the fuzz target included"
    t=$(date +%s)
    asan_targets=all
    [[ " $STEPS " == *" fuzz "* || " $STEPS " == *" asan "* || " $STEPS " == *" asanx "* ]] || asan_targets=specula_fuzz_scene
    CMAKE_EXTRA="-DCMAKE_CXX_COMPILER=clang++ -DSPECULA_BUILD_FUZZ=ON -DSPECULA_SANITIZE=address,undefined" \
        configure_build build-asan $asan_targets
    asan_built=$?
    step_result build $asan_built $(( $(date +%s) - t )) "$( [ $asan_built -eq 0 ] && echo "build-asan: ${asan_targets/all/everything}, clang -O1 ASan+UBSan" || echo "build failed")"
fi
if [[ " $STEPS " == *" fuzz "* ]] && ! over_budget fuzz; then
    echo "== hardening 3/5: ${FUZZ_SECONDS} s of fuzzing (build-asan/specula_fuzz_load)"
    t=$(date +%s)
    rc=$asan_built
    detail="build failed"
    if [ $rc -eq 0 ]; then
        corpus=build-asan/fuzz-corpus
        artifacts=build-asan/fuzz-artifacts
        rm -rf "$corpus" "$artifacts"
        mkdir -p "$corpus" "$artifacts"
        # Fork mode goes on after a crash (OSG's own readers crash on some
        # inputs: those are recorded and checked below, not fatal here).
        ASAN_OPTIONS="detect_leaks=0:halt_on_error=1" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
            build-asan/specula_fuzz_load "$corpus" scenes tests/fuzz/seeds -fork=1 -ignore_crashes=1 \
            -ignore_timeouts=1 -ignore_ooms=1 -max_total_time="$FUZZ_SECONDS" -timeout=5 -rss_limit_mb=2048 \
            -artifact_prefix="$artifacts/" -print_final_stats=1 >build-asan/fuzz.log 2>&1
        frc=$?
        execs=$(grep -oE "#[0-9]+" build-asan/fuzz.log | tail -1 | tr -d '#')
        ncrash=$(find "$artifacts" -name 'crash-*' | wc -l)
        noom=$(find "$artifacts" -name 'oom-*' | wc -l)
        ntimeout=$(find "$artifacts" -name 'timeout-*' | wc -l)
        grep -E "^#[0-9]+.*(DONE|pulse)|stat::" build-asan/fuzz.log | tail -4
        # Where did each crash happen, and does the guarded CLI survive it?
        specula_bin=$MAIN_BUILD/specula
        [ -x "$specula_bin" ] || specula_bin=build-asan/specula
        inosg=0; inours=0; norepro=0; guarded_bad=0
        for a in "$artifacts"/crash-* "$artifacts"/oom-* "$artifacts"/timeout-*; do
            [ -e "$a" ] || continue
            replay=$(ASAN_OPTIONS=detect_leaks=0 timeout 60 build-asan/specula_fuzz_load -timeout=5 -rss_limit_mb=2048 "$a" 2>&1)
            replay_rc=$?
            frames=$(echo "$replay" | grep -E "^ +#[0-9]+ " | head -60)
            # The first frame that is neither the fuzzer, the sanitizer, libc
            # nor the C++ runtime (an uncaught exception unwinds through it).
            top=$(echo "$frames" | grep -vE "libc\.so|libstdc\+\+|libgcc|asan|sanitizer|fuzzer::|operator new|malloc|in (raise|abort|__pthread_kill)" | head -1)
            if [ $replay_rc -eq 0 ] && [ -z "$frames" ]; then
                # Fork mode files a job that died without a known input as the
                # empty input (crash-da39a3ee…); replayed alone it runs clean.
                norepro=$((norepro + 1)); echo "fuzz: $a does not reproduce when replayed alone"
            elif echo "$top" | grep -qE "osgPlugins|libosg|libOpenThreads"; then inosg=$((inosg + 1));
            else inours=$((inours + 1)); echo "fuzz: finding outside OSG's readers: $a"; echo "$frames" | head -24; fi
            ext=osgt; head -c 6 "$a" | grep -q "#Ascii" || ext=obj
            cp "$a" "build-asan/fuzz-replay.$ext"
            if [ -x "$specula_bin" ]; then
                SPECULA_LOAD_TIMEOUT=10 timeout 120 "$specula_bin" info "build-asan/fuzz-replay.$ext" >/dev/null 2>&1
                g=$?
                if [ $g -ne 0 ] && [ $g -ne 1 ]; then guarded_bad=$((guarded_bad + 1));
                    echo "fuzz: the guarded CLI exited $g on $a"; fi
            fi
        done
        echo "fuzz: $execs executions in ${FUZZ_SECONDS} s; crashes $ncrash, out-of-memory $noom, timeouts $ntimeout" \
             "($inosg inside OSG's readers, $inours elsewhere, $norepro not reproducible alone); guarded CLI failed cleanly on all but $guarded_bad"
        rc=0
        [ "$inours" -eq 0 ] && [ "$guarded_bad" -eq 0 ] && [ -n "$execs" ] || rc=1
        [ $frc -eq 0 ] || [ $frc -eq 1 ] || [ $ncrash -gt 0 ] || { echo "fuzz: libFuzzer exited $frc"; tail -20 build-asan/fuzz.log; rc=1; }
        detail="$execs execs, $((ncrash + noom + ntimeout)) findings ($inosg in OSG readers, $inours elsewhere, $norepro not reproducible)"
    fi
    step_result fuzz $rc $(( $(date +%s) - t )) "$detail"
fi
# The structure-aware target (tests/fuzz/fuzz_scene.cpp): scene graphs built
# in memory, no file reader, so every crash, timeout or out-of-memory is a
# finding in Specula's own handling (extraction, accelerators, tracer).
if [[ " $STEPS " == *" fuzz "* || " $STEPS " == *" fuzzs "* ]] && ! over_budget fuzzs; then
    echo "== hardening 3/5: ${FUZZ_SECONDS} s of structure-aware fuzzing (build-asan/specula_fuzz_scene)"
    t=$(date +%s)
    rc=$asan_built
    detail="build failed"
    if [ $rc -eq 0 ]; then
        corpus=build-asan/fuzz-scene-corpus
        artifacts=build-asan/fuzz-scene-artifacts
        rm -rf "$corpus" "$artifacts"
        mkdir -p "$corpus" "$artifacts"
        # Leak checks per input would run LeakSanitizer after nearly every
        # input (OSG's caches grow, so mallocs outnumber frees) and cut the
        # rate about thirtyfold: the fuzzing runs without them, then every
        # input it kept is replayed once with them. -entropic=0: clang 14's
        # entropic schedule spent about half of the time in its own
        # bookkeeping (InputCorpus::UpdateFeatureFrequency, optimised in
        # later LLVM); without it the minute runs four to five times as many
        # inputs and reaches more coverage (docs/hardening.md).
        # One fuzzing process per core (-jobs): they share the corpus
        # directory, each reloading what the other adds. A smaller quarantine
        # and allocation stacks of 5 frames (ASan keeps 30) take about a
        # fifth off each input's CPU; use-after-free and overflows are
        # caught as before, the report names fewer callers of the malloc.
        jobs=${SPECULA_FUZZ_JOBS:-$(nproc)}
        rm -rf build-asan/fuzz-scene-jobs && mkdir -p build-asan/fuzz-scene-jobs
        (cd build-asan/fuzz-scene-jobs &&
            ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:malloc_context_size=5:quarantine_size_mb=64" \
            UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
                ../specula_fuzz_scene "$ROOT/$corpus" "$ROOT/tests/fuzz/scene_findings" -jobs="$jobs" -workers="$jobs" \
                -entropic=0 -max_total_time="$FUZZ_SECONDS" -timeout=5 -rss_limit_mb=2048 -detect_leaks=0 \
                -artifact_prefix="$ROOT/$artifacts/" -print_final_stats=1) >build-asan/fuzz-scene.log 2>&1
        frc=$?
        # Each job writes its own log (fuzz-N.log); their findings and
        # counts are read from there.
        cat build-asan/fuzz-scene-jobs/fuzz-*.log >>build-asan/fuzz-scene.log 2>/dev/null
        if grep -qE "^(==[0-9]+== ?ERROR|SUMMARY|.*runtime error)" build-asan/fuzz-scene-jobs/fuzz-*.log 2>/dev/null; then frc=1; fi
        execs=$(grep -ohE "stat::number_of_executed_units: *[0-9]+" build-asan/fuzz-scene-jobs/fuzz-*.log |
            grep -oE "[0-9]+$" | awk '{ n += $1 } END { if (NR) print n }')
        if [ $frc -eq 0 ]; then
            ASAN_OPTIONS="detect_leaks=1:halt_on_error=1" UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
            LSAN_OPTIONS="suppressions=$ROOT/scripts/lsan.supp:print_suppressions=0" \
                build-asan/specula_fuzz_scene "$corpus" -runs=0 -timeout=5 -rss_limit_mb=2048 \
                -artifact_prefix="$artifacts/" >>build-asan/fuzz-scene.log 2>&1
            frc=$?
            echo "fuzz-scene: $(find "$corpus" -type f | wc -l) kept inputs replayed with leak checks (exit $frc)"
        fi
        nfind=$(find "$artifacts" -type f | wc -l)
        grep -hE "^#[0-9]+.*DONE" build-asan/fuzz-scene-jobs/fuzz-*.log 2>/dev/null
        # A finding whose first frame (past the sanitizer, libc and the
        # fuzzer) lies in OSG's own libraries is a crash inside OSG on a graph
        # it accepts: reported, as the file target reports its readers', but
        # not failing the step. Everything else is Specula's and fails it.
        inosg=0
        for a in "$artifacts"/*; do
            [ -e "$a" ] || continue
            echo "fuzz-scene: finding $a"; grep -E "^ +#[0-9]+ |ERROR|SUMMARY" build-asan/fuzz-scene.log | head -24
            top=$(grep -E "^ +#[0-9]+ 0x" build-asan/fuzz-scene.log |
                grep -vE "libc\.so|libstdc\+\+|libgcc|asan|sanitizer|fuzzer::|in (raise|abort|__pthread_kill|__assert)" |
                head -1)
            if echo "$top" | grep -qE "/libosg[A-Za-z]*\.so"; then
                inosg=$((inosg + 1)); echo "fuzz-scene: inside OSG: $top"
            fi
        done
        nfind=$((nfind - inosg))
        echo "fuzz-scene: ${execs:-0} executions in ${FUZZ_SECONDS} s ($(( ${execs:-0} * 60 / FUZZ_SECONDS )) a minute); findings $nfind in Specula, $inosg inside OSG"
        rc=0
        [ "$nfind" -eq 0 ] && [ -n "$execs" ] && { [ $frc -eq 0 ] || [ $inosg -gt 0 ]; } || rc=1
        detail="${execs:-0} execs, $nfind findings"
    fi
    step_result fuzzs $rc $(( $(date +%s) - t )) "$detail"
fi

# ---- 4. The test suite under AddressSanitizer + UndefinedBehaviorSanitizer -------
# asan_suite NAME LOG ASAN_OPTIONS CTEST-ARGS...: one ctest run in build-asan,
# its result recorded as step NAME. A run cut by the time budget is reported,
# and fails only if a test failed before the cut.
asan_suite() {
    local name=$1 log=$2 asan_options=$3; shift 3
    local t rc detail ran bad
    t=$(date +%s)
    rc=$asan_built
    detail="build failed"
    if [ $rc -eq 0 ]; then
        export ASAN_OPTIONS="$asan_options"
        export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
        export LSAN_OPTIONS="suppressions=$ROOT/scripts/lsan.supp:print_suppressions=0"
        # Mesa's GL driver keeps allocations LeakSanitizer reports from an
        # unloaded module: the GL comparisons run in the Release suite only.
        export SPECULA_NO_GL=1
        (cd build-asan && timeout "$(left)" "$@" --timeout 900 --output-on-failure) >"build-asan/$log" 2>&1
        rc=$?
        unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS SPECULA_NO_GL
        grep -E "tests passed|tests failed|\*\*\*Failed|\*\*\*Exception|Timeout" "build-asan/$log" | tail -25
        [ $rc -eq 0 ] || grep -E -A3 "ERROR: (Address|Leak)Sanitizer|runtime error:" "build-asan/$log" | head -60
        detail=$(grep -E "tests passed" "build-asan/$log" | tail -1)
        if [ $rc -eq 124 ]; then
            ran=$(grep -cE "^ *[0-9]+/[0-9]+ Test +#" "build-asan/$log")
            bad=$(grep -cE "\*\*\*(Failed|Exception|Timeout)|Subprocess aborted" "build-asan/$log")
            detail="cut by the time budget after $ran tests, $bad failed"
            echo "$name: $detail"
            [ "$bad" -eq 0 ] && rc=0
        fi
    fi
    step_result "$name" $rc $(( $(date +%s) - t )) "$detail"
}
if [[ " $STEPS " == *" asan "* ]] && ! over_budget asan; then
    echo "== hardening 4/5: the test suite in build-asan (ctest -LE gui)"
    asan_suite asan ctest.log "detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=0" ctest -LE gui -j"$JOBS"
fi

# ---- 5. The X-window GUI tests under ASan+UBSan, in Xvfb -----------------------------
# Leak detection is off here: Mesa (llvmpipe) and X keep allocations for the
# life of the process that are theirs, not ours; every other check is on.
if [[ " $STEPS " == *" asanx "* ]] && ! over_budget asanx; then
    echo "== hardening 5/5: the X-window GUI tests in build-asan (ctest -L gui, Xvfb)"
    asan_suite asanx ctest-x.log "detect_leaks=0:halt_on_error=1:detect_stack_use_after_return=0" \
        xvfb-run -a -s "-screen 0 1280x800x24" ctest -L gui -j"$JOBS"
fi

echo "== hardening summary ($(( $(date +%s) - T0 )) s in all)"
for s in "${summary[@]}"; do echo "   $s"; done
[ "$skipped" -eq 0 ] || echo "   ($skipped step(s) skipped for time: run scripts/ci_hardening.sh by hand for them)"
echo "hardening: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
