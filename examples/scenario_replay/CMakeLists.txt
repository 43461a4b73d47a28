# The runtime's scenario replay (replay.cpp) against an installed spoofguard, natively or cross
# (docs/firmware.md):
#   cmake -S examples/scenario_replay -B build/replay_arm -DCMAKE_PREFIX_PATH=<prefix> \
#         -DCMAKE_TOOLCHAIN_FILE=examples/scenario_replay/arm-linux-gnueabihf.cmake -DREPLAY_SCALAR=float
#   spoofguard-sim <scenario> --out run --no-figures
#   qemu-arm build/replay_arm/scenario_replay run/trajectory.csv run/path.csv closed replay.csv
cmake_minimum_required(VERSION 3.25)
project(spoofguard_scenario_replay LANGUAGES CXX)

find_package(spoofguard 0.1 REQUIRED)

set(REPLAY_SCALAR "float" CACHE STRING "the scalar the control loop runs in: float or double")
set_property(CACHE REPLAY_SCALAR PROPERTY STRINGS float double)
if(NOT REPLAY_SCALAR MATCHES "^(float|double)$")
  message(FATAL_ERROR "REPLAY_SCALAR: expected float or double, got \"${REPLAY_SCALAR}\"")
endif()
set(REPLAY_MODEL "${spoofguard_MODELS_DIR}/car_like_paper.toml" CACHE FILEPATH "model file of the scenario")
set(REPLAY_GAINS "${spoofguard_MODELS_DIR}/gains/paper_gains.json" CACHE FILEPATH
    "gains record, emitted as given; empty: synthesize and certify the gains for REPLAY_SCALAR")

if(REPLAY_GAINS)
  spoofguard_generate_gains(TARGET replay_gains MODEL "${REPLAY_MODEL}" GAINS "${REPLAY_GAINS}")
else()
  spoofguard_generate_gains(TARGET replay_gains MODEL "${REPLAY_MODEL}" SCALAR "${REPLAY_SCALAR}")
endif()
get_target_property(model_name replay_gains SPOOFGUARD_GAINS_NAME)

add_executable(scenario_replay replay.cpp)
target_link_libraries(scenario_replay PRIVATE replay_gains)
target_compile_definitions(scenario_replay PRIVATE
  "SPOOFGUARD_REPLAY_GAINS_HEADER=\"${model_name}_gains.hpp\""
  "SPOOFGUARD_REPLAY_GAINS_NAMESPACE=spoofguard::gains::${model_name}"
  "SPOOFGUARD_REPLAY_SCALAR=${REPLAY_SCALAR}")
# As firmware builds the runtime: no exceptions, no RTTI, strict about float/double mixing. Float is
# built as the Cortex-M4 example is (-Os, a*b+c contracted into fused multiply-adds where the FPU
# has them); double with no contraction, so that it reproduces spoofguard-sim's x86-64 arithmetic
# (which has no FMA without -march) and shows the harness adds no error of its own.
target_compile_options(scenario_replay PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror -Wdouble-promotion
  $<IF:$<STREQUAL:${REPLAY_SCALAR},float>,-Os -ffp-contract=fast,-O2 -ffp-contract=off>)
