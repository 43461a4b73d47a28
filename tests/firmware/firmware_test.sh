#!/usr/bin/env bash
# The firmware path of docs/firmware.md, one step per ctest test (tests/firmware/CMakeLists.txt):
#   firmware_test.sh STEP BUILD_DIR SOURCE_DIR WORK_DIR
# install       cmake --install BUILD_DIR into WORK_DIR/prefix; the package's files are there
# host_app      examples/host_app against the prefix: configure, build (synth at build time), run
# runtime_only  add_subdirectory(SOURCE_DIR) with SPOOFGUARD_RUNTIME_ONLY=ON: no solver looked for
# cortex_m4     examples/cortex_m4 (C99 main on the C API) with arm-none-eabi: links; check_image.py
#               (symbols, sizes; budgets: state <= 160 B, step code <= 4096 B)
# cortex_m4_violations  check_image.py fails an image with heap, double math, recursion (through
#               calls and through tail calls), indirect calls (from the tick and from the start)
#               and a big state
# cortex_m4_qemu  the Cortex-M4F image (examples/cortex_m4, qemu_replay.elf) on an emulated STM32F405
#               (qemu-system-arm -M netduinoplus2), the heading scenario by semihosting: within the
#               float tolerances of spoofguard-sim's run; instructions per tick by -icount, checked
#               against an instruction trace of the first ticks; the cycle estimate against budgets
# replay_paper  the paper's observer scenario: host double replay == spoofguard-sim; the float
#               runtime on ARM (arm-linux-gnueabihf, qemu-arm) within the stated tolerances
# replay_heading  the same with gains synthesized and certified for float; spoofguard-verify
#               --scalar float passes on them
set -euo pipefail
step=$1 build=$2 source=$3 work=$4
prefix="$work/prefix"
mkdir -p "$work"
log() { printf 'firmware_test %s: %s\n' "$step" "$*"; }
# "closed" or "open", as the scenario's path file says ([path] file = "...", relative to the scenario).
path_closedness() {  # SCENARIO
  local path_file
  path_file="$(dirname "$1")/$(sed -n 's/^file *= *"\(.*\)".*/\1/p' "$1" | head -1)"
  if grep -q '^closed *= *true' "$path_file"; then echo closed; else echo open; fi
}
configure_and_build() {  # DIR SOURCE [cmake args...]
  local dir=$1 src=$2
  shift 2
  rm -rf "$dir"
  cmake -S "$src" -B "$dir" -DCMAKE_PREFIX_PATH="$prefix" "$@" >"$dir.configure.log" 2>&1 ||
    { cat "$dir.configure.log"; return 1; }
  cmake --build "$dir" -j 2 >"$dir.build.log" 2>&1 || { cat "$dir.build.log"; return 1; }
}
# The tolerances of the float replays (docs/firmware.md, measured figures there): float has 24
# significant bits and the estimate integrates positions of up to ~60 m over 3,600 steps; the
# pointwise path error is the loosest because a float run passes a corner a few steps apart from
# the double run (the along-track position is not fed back), the rmse over the run is tight.
float_tolerances=(--estimate-error 5e-3 --heading-error 5e-4 --theta 5e-3 --path-error 0.5 --path-rmse 0.02
                  --alarm-steps 5)
# The Cortex-M4F image under qemu-system-arm: tighter on what the observer computes, from float
# rounding alone. Independent roundings of at most ulp(X) per step of a quantity of magnitude X add
# up like a random walk, to about sqrt(N) ulp(X) over N = 3,601 steps (the observer's damping only
# shrinks that); the tolerances are 4 times it: the positions (|x| < 64 m, ulp 3.8e-6 m)
# 4 x 60 x 3.8e-6 = 9.2e-4 -> 1e-3 m for the estimate and theta, the heading (|phi| <= pi, ulp
# 2.4e-7) 4 x 60 x 2.4e-7 = 5.7e-5 -> 6e-5 rad. The path error is as loose as the user-mode
# replay's (the corner shift).
qemu_float_tolerances=(--estimate-error 1e-3 --heading-error 6e-5 --theta 1e-3 --path-error 0.5 --path-rmse 0.02
                       --alarm-steps 5)
# The host double replay runs spoofguard-sim's arithmetic: bit for bit. On ARM the double run
# differs only where glibc's armhf libm rounds sin/cos/tan differently in the last bit.
host_double_tolerances=(--estimate-error 0 --heading-error 0 --theta 0 --path-error 0 --path-rmse 0
                        --vehicle 0 --command 0)
arm_double_tolerances=(--estimate-error 1e-9 --heading-error 1e-9 --theta 1e-9 --path-error 1e-9 --path-rmse 1e-9
                       --vehicle 1e-9 --command 1e-9)

case "$step" in
  install)
    # Installed into one folder, then moved: the package must be relocatable.
    rm -rf "$prefix" "$prefix.staging"
    cmake --install "$build" --prefix "$prefix.staging" >"$work/install.log"
    mv "$prefix.staging" "$prefix"
    for file in include/spoofguard/runtime/runtime.hpp include/spoofguard/runtime/control_loop.hpp \
                bin/spoofguard-synth bin/spoofguard-verify bin/spoofguard-sim bin/spoofguard-emit \
                share/cmake/spoofguard/spoofguardConfig.cmake share/cmake/spoofguard/spoofguardConfigVersion.cmake \
                share/cmake/spoofguard/spoofguardTargets.cmake share/cmake/spoofguard/SpoofguardGenerateGains.cmake \
                share/spoofguard/models/car_like_heading.toml share/spoofguard/models/scenarios/paper_observer_feedback.toml; do
      [ -e "$prefix/$file" ] || { log "missing $prefix/$file"; exit 1; }
    done
    # Nothing else: no static library, no private header, no source of the models layer.
    unexpected=$(cd "$prefix" && find . -type f \( -name '*.a' -o -name '*.cpp' -o -path './include/spoofguard/models/*' \) | head -5)
    [ -z "$unexpected" ] || { log "unexpected files installed: $unexpected"; exit 1; }
    # No path of the staging folder (or of this build) in the package files.
    if grep -rl -e "$prefix.staging" -e "$build" "$prefix/share/cmake/spoofguard"; then
      log "the package files above hold absolute paths: not relocatable"
      exit 1
    fi
    "$prefix/bin/spoofguard-synth" --version
    log "installed into $prefix"
    ;;
  host_app)
    configure_and_build "$work/host_app" "$source/examples/host_app"
    # The gains came from the installed synth, not from this build tree.
    grep -q "^\\$ $prefix/bin/spoofguard-synth " "$work/host_app/generated/vehicle_gains/car_like_heading_synth.log" ||
      { log "the header was not generated by $prefix/bin/spoofguard-synth"; exit 1; }
    "$work/host_app/host_app"
    # Pointed at another install, the project takes that install's tools, not the cached ones.
    rm -rf "$work/prefix2" && cp -r "$prefix" "$work/prefix2"
    cmake -S "$source/examples/host_app" -B "$work/host_app" -Dspoofguard_DIR="$work/prefix2/share/cmake/spoofguard" >/dev/null
    grep -q "^SPOOFGUARD_SYNTH_EXECUTABLE:FILEPATH=$work/prefix2/bin/spoofguard-synth\$" "$work/host_app/CMakeCache.txt" ||
      { log "switching spoofguard_DIR kept the old spoofguard-synth"; exit 1; }
    # A tool the project chose itself stays.
    cmake -S "$source/examples/host_app" -B "$work/host_app" -DSPOOFGUARD_SYNTH_EXECUTABLE="$prefix/bin/spoofguard-synth" >/dev/null
    grep -q "^SPOOFGUARD_SYNTH_EXECUTABLE:FILEPATH=$prefix/bin/spoofguard-synth\$" "$work/host_app/CMakeCache.txt" ||
      { log "the package overrode the project's own SPOOFGUARD_SYNTH_EXECUTABLE"; exit 1; }
    rm -rf "$work/prefix2"
    ;;
  runtime_only)
    dir="$work/runtime_only"
    configure_and_build "$dir" "$source/tests/firmware/runtime_only_consumer" -DSPOOFGUARD_SOURCE_DIR="$source"
    "$dir/runtime_only_consumer"
    # Not one of the solver, model or tool dependencies was looked for.
    if grep -E '^(IPOPT_|NLopt_DIR|CHOLMOD|Eigen3_DIR|tomlplusplus_DIR|nlohmann_json_DIR|CLI11_DIR|GTest_DIR|benchmark_DIR)' "$dir/CMakeCache.txt"; then
      log "SPOOFGUARD_RUNTIME_ONLY=ON still looked for the dependencies above"
      exit 1
    fi
    log "runtime only: no dependency looked for"
    ;;
  cortex_m4)
    dir="$work/cortex_m4"
    configure_and_build "$dir" "$source/examples/cortex_m4" \
      -DCMAKE_TOOLCHAIN_FILE="$source/examples/cortex_m4/arm-none-eabi.cmake"
    grep -A3 'Memory region' "$dir.build.log" || true
    # The goals of docs/firmware.md: the ControlLoop refers to the gains in flash (state <= 160 B),
    # step code <= 4 KiB; check_image.py fails above either.
    python3 "$source/examples/cortex_m4/check_image.py" "$dir/firmware.elf" --map "$dir/firmware.map" \
      --max-state 160 --max-step-code 4096 --no-recursion-from spoofguard_start --no-recursion-from spoofguard_set_path \
      --json "$work/cortex_m4_sizes.json"
    # A default Path is all zero bytes, so the C API's static path is in .bss: its initial image
    # would otherwise take 460 B of flash (.data).
    arm-none-eabi-objdump -t "$dir/firmware.elf" | grep -E 'CApiLoop.*5path_E$' | grep -qF ' .bss' ||
      { log "the C API's path is not in .bss:"; arm-none-eabi-objdump -t "$dir/firmware.elf" | grep 'path_E'; exit 1; }
    ;;
  cortex_m4_violations)
    # An image that breaks every rule: check_image.py must fail it and name each violation.
    dir="$work/violations"
    rm -rf "$dir" && mkdir -p "$dir"
    flags=(-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -Os -ffunction-sections -fdata-sections)
    arm-none-eabi-gcc "${flags[@]}" -c "$source/examples/cortex_m4/startup.c" -o "$dir/startup.o"
    arm-none-eabi-g++ "${flags[@]}" -std=c++17 -fno-exceptions -fno-rtti -c "$source/tests/firmware/violations.cpp" -o "$dir/violations.o"
    arm-none-eabi-g++ "${flags[@]}" -std=c++17 -fexceptions -frtti -c "$source/tests/firmware/violations_eh.cpp" -o "$dir/violations_eh.o"
    arm-none-eabi-g++ "${flags[@]}" -nostartfiles --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections \
      -T"$source/examples/cortex_m4/stm32f4.ld" -Wl,-Map="$dir/violations.map" \
      "$dir/startup.o" "$dir/violations.o" "$dir/violations_eh.o" -lm -o "$dir/violations.elf"
    status=0
    python3 "$source/examples/cortex_m4/check_image.py" "$dir/violations.elf" --map "$dir/violations.map" \
      --no-recursion-from spoofguard_start >"$dir/check.log" 2>&1 || status=$?
    cat "$dir/check.log"
    [ "$status" -eq 1 ] || { log "check_image.py exited $status on a violating image, expected 1"; exit 1; }
    for expected in "forbidden symbol (operator new)" "forbidden symbol (operator delete)" "forbidden symbol (heap): malloc" \
                    "forbidden symbol (C++ exception/runtime ABI): __cxa_throw" "forbidden symbol (unwinder)" \
                    "forbidden symbol (RTTI (type_info))" \
                    "double-precision soft-float helper on the step path: __aeabi_dmul" \
                    "double-precision libm function on the step path: sqrt" \
                    "indirect branch on the step path in spoofguard_tick" \
                    "recursion on the step path (a cycle in the call graph, no stack bound): walk_tree -> walk_tree" \
                    "recursion on the step path (a cycle in the call graph, no stack bound): ping -> pong -> ping" \
                    "recursion on the step path (a cycle in the call graph, no stack bound): countdown_odd -> countdown_even -> countdown_odd" \
                    "recursion reachable from spoofguard_start (a cycle in the call graph, no stack bound): load_waypoints -> load_waypoints" \
                    "indirect branch reachable from spoofguard_start in run_start_hook" \
                    "state 2048 B exceeds the budget of 512 B"; do
      grep -qF "$expected" "$dir/check.log" || { log "check_image.py did not report: $expected"; exit 1; }
    done
    # The tail-called function is on the step path (the traversal followed b.w).
    grep -qF "finish_in_double" "$dir/check.log" || { log "the tail call was not followed"; exit 1; }
    # The countdown cycle is made of tail calls only: each branches to the other with b/b.w, no bl,
    # so the cycle reported above was found through tail calls.
    for pair in countdown_odd:countdown_even countdown_even:countdown_odd; do
      caller=${pair%%:*} callee=${pair##*:}
      body=$(arm-none-eabi-objdump -d --no-show-raw-insn "$dir/violations.elf" |
             sed -n "/^[0-9a-f]* <$caller>:\$/,/^\$/p")
      grep -qE "\s(b|b\.w|b\.n)\s+[0-9a-f]+ <$callee>" <<<"$body" ||
        { log "$caller does not tail-call $callee (no b/b.w to it): the tail-call cycle tests nothing"; exit 1; }
      if grep -qE "\sbl\s+[0-9a-f]+ <$callee>" <<<"$body"; then
        log "$caller calls $callee with bl: not a tail call"; exit 1
      fi
    done
    log "every violation reported"
    ;;
  cortex_m4_qemu)
    command -v qemu-system-arm >/dev/null || { log "qemu-system-arm not found (scripts/install-deps installs it)"; exit 1; }
    dir="$work/cortex_m4_qemu"
    configure_and_build "$dir" "$source/examples/cortex_m4" \
      -DCMAKE_TOOLCHAIN_FILE="$source/examples/cortex_m4/arm-none-eabi.cmake"
    scenario="$prefix/share/spoofguard/models/scenarios/heading_observer_feedback.toml"
    record="$dir/generated/vehicle_gains/car_like_heading_gains.json"
    "$prefix/bin/spoofguard-sim" "$scenario" --gains "$record" --out "$dir/sim" --quiet  # figures: path.csv
    host="$source/tests/firmware/semihosted_replay.py"
    # netduinoplus2's SysTick runs on the 168 MHz core clock; -icount shift=5 makes every instruction
    # 2^5 ns of virtual time, so SysTick counts 168e6 * 32 / 1e9 = 5.376 per instruction.
    emulate=(timeout 300 qemu-system-arm -M netduinoplus2 -nographic -monitor none -serial none
             -semihosting-config enable=on,target=native -kernel "$dir/qemu_replay.elf")
    closed=$(path_closedness "$scenario")
    python3 "$host" pack "$dir/sim/trajectory.csv" "$dir/sim/path.csv" "$closed" "$dir/replay.in"
    (cd "$dir" && "${emulate[@]}" -icount shift=5,align=off,sleep=off)
    python3 "$host" unpack "$dir/replay.in" "$dir/replay.out" "$dir/replay.csv" --counts-per-instruction 5.376 \
      --ticks "$dir/ticks.csv"
    python3 "$source/tests/firmware/compare_replay.py" "$dir/sim/trajectory.csv" "$dir/replay.csv" \
      "${qemu_float_tolerances[@]}" --label "Cortex-M4F image (qemu-system-arm netduinoplus2)"
    # The second route to the instruction counts: a trace of every instruction of the first 40 ticks.
    python3 "$host" pack "$dir/sim/trajectory.csv" "$dir/sim/path.csv" "$closed" "$dir/replay.in" --rows 40 --no-truth
    (cd "$dir" && "${emulate[@]}" -singlestep -d exec,nochain -D "$dir/trace.log")
    python3 "$source/tests/firmware/count_instructions.py" "$dir/qemu_replay.elf" "$dir/trace.log" \
      --icount-ticks "$dir/ticks.csv" --json "$work/cortex_m4_cycles.json"
    rm -f "$dir/trace.log"
    ;;
  replay_paper|replay_heading)
    if [ "$step" = replay_paper ]; then
      scenario="$prefix/share/spoofguard/models/scenarios/paper_observer_feedback.toml"
      model="$prefix/share/spoofguard/models/car_like_paper.toml"
      gains_args=(-DREPLAY_MODEL="$model" -DREPLAY_GAINS="$prefix/share/spoofguard/models/gains/paper_gains.json")
      name=car_like_paper
    else
      scenario="$prefix/share/spoofguard/models/scenarios/heading_observer_feedback.toml"
      model="$prefix/share/spoofguard/models/car_like_heading.toml"
      gains_args=(-DREPLAY_MODEL="$model" -DREPLAY_GAINS=)
      name=car_like_heading
    fi
    closed=$(path_closedness "$scenario")
    run="$work/$step.sim"
    toolchain="$source/examples/scenario_replay/arm-linux-gnueabihf.cmake"
    configure_and_build "$work/$step.arm_float" "$source/examples/scenario_replay" "${gains_args[@]}" \
      -DREPLAY_SCALAR=float -DCMAKE_TOOLCHAIN_FILE="$toolchain"
    record="$work/$step.arm_float/generated/replay_gains/${name}_gains.json"
    if [ "$step" = replay_heading ]; then
      # What the firmware holds is what was certified: the float gains pass every check for float.
      "$prefix/bin/spoofguard-verify" "$model" --gains "$record" --scalar float --json "$work/$step.verify.json" |
        tail -3
      log "spoofguard-verify --scalar float passed on $record"
    fi
    # The double run to replay: spoofguard-sim with these very gains (the record's doubles).
    "$prefix/bin/spoofguard-sim" "$scenario" --gains "$record" --out "$run" --quiet  # figures: path.csv
    configure_and_build "$work/$step.host_double" "$source/examples/scenario_replay" "${gains_args[@]}" -DREPLAY_SCALAR=double
    configure_and_build "$work/$step.arm_double" "$source/examples/scenario_replay" "${gains_args[@]}" \
      -DREPLAY_SCALAR=double -DCMAKE_TOOLCHAIN_FILE="$toolchain"
    file "$work/$step.arm_float/scenario_replay" | grep -q 'ARM' || { log "the replay is not an ARM executable"; exit 1; }
    "$work/$step.host_double/scenario_replay" "$run/trajectory.csv" "$run/path.csv" "$closed" "$work/$step.host_double.csv"
    qemu-arm "$work/$step.arm_double/scenario_replay" "$run/trajectory.csv" "$run/path.csv" "$closed" "$work/$step.arm_double.csv"
    qemu-arm "$work/$step.arm_float/scenario_replay" "$run/trajectory.csv" "$run/path.csv" "$closed" "$work/$step.arm_float.csv"
    compare="$source/tests/firmware/compare_replay.py"
    python3 "$compare" "$run/trajectory.csv" "$work/$step.host_double.csv" "${host_double_tolerances[@]}" --label "host double replay"
    python3 "$compare" "$run/trajectory.csv" "$work/$step.arm_double.csv" "${arm_double_tolerances[@]}" --label "ARM double replay (qemu-arm)"
    python3 "$compare" "$run/trajectory.csv" "$work/$step.arm_float.csv" "${float_tolerances[@]}" --label "ARM float replay (qemu-arm)"
    ;;
  *)
    log "unknown step"
    exit 2
    ;;
esac
