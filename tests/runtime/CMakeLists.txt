# tests for runtime/ (one executable per unit)
spoofguard_add_test(runtime_car_like_test SOURCES car_like_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_controller_test SOURCES controller_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_path_test SOURCES path_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_observer_test SOURCES observer_test.cpp LIBS spoofguard::runtime Eigen3::Eigen)
spoofguard_add_test(runtime_alarm_test SOURCES alarm_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_nan_test SOURCES nan_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_allocation_test SOURCES allocation_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_control_loop_test SOURCES control_loop_test.cpp LIBS spoofguard::runtime)

# compile-only: the runtime as firmware builds it (no exceptions, no RTTI, stricter warnings)
add_library(runtime_freestanding_check OBJECT freestanding_check.cpp)
target_link_libraries(runtime_freestanding_check PRIVATE spoofguard::runtime)
target_compile_options(runtime_freestanding_check PRIVATE -fno-exceptions -fno-rtti
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wconversion -Wdouble-promotion -Wold-style-cast -Wfloat-equal)

# The C API (c_api.h) from C99, as a C firmware compiles it, against the C++ ControlLoop.
enable_language(C)
add_library(runtime_c_api_client OBJECT c_api_client.c)
target_include_directories(runtime_c_api_client PRIVATE "${PROJECT_SOURCE_DIR}/runtime/include")
target_compile_options(runtime_c_api_client PRIVATE -std=c99 -Wall -Wextra -Werror -pedantic)
spoofguard_add_test(runtime_c_api_test SOURCES c_api_test.cpp $<TARGET_OBJECTS:runtime_c_api_client>
                    LIBS spoofguard::runtime spoofguard::paper_gains)
