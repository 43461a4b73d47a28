# A standalone project that uses an installed spoofguard (docs/firmware.md):
#   cmake -S examples/host_app -B build/host_app -DCMAKE_PREFIX_PATH=<spoofguard prefix>
#   cmake --build build/host_app && build/host_app/host_app
# It is not part of spoofguard's own build; tests/firmware builds it against a temporary prefix.
cmake_minimum_required(VERSION 3.25)
project(spoofguard_host_app LANGUAGES CXX)

find_package(spoofguard 0.1 REQUIRED)

# The vehicle's model file: by default the installed heading model (position attacked, heading
# measured and trusted), whose gains spoofguard-synth can certify.
set(HOST_APP_MODEL "${spoofguard_MODELS_DIR}/car_like_heading.toml" CACHE FILEPATH "model file of the vehicle")

# Synthesized, verified and written at build time; the build fails with synth's reason otherwise.
spoofguard_generate_gains(TARGET vehicle_gains MODEL "${HOST_APP_MODEL}")

add_executable(host_app main.cpp)
target_link_libraries(host_app PRIVATE vehicle_gains)  # brings spoofguard::runtime
target_compile_options(host_app PRIVATE -Wall -Wextra -Werror)
