# tests for runtime/ (one executable per unit)
spoofguard_add_test(runtime_car_like_test SOURCES car_like_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_controller_test SOURCES controller_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_path_test SOURCES path_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_observer_test SOURCES observer_test.cpp LIBS spoofguard::runtime Eigen3::Eigen)
spoofguard_add_test(runtime_alarm_test SOURCES alarm_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_nan_test SOURCES nan_test.cpp LIBS spoofguard::runtime)
spoofguard_add_test(runtime_allocation_test SOURCES allocation_test.cpp LIBS spoofguard::runtime)

# compile-only: the runtime as firmware builds it (no exceptions, no RTTI, stricter warnings)
add_library(runtime_freestanding_check OBJECT freestanding_check.cpp)
target_link_libraries(runtime_freestanding_check PRIVATE spoofguard::runtime)
target_compile_options(runtime_freestanding_check PRIVATE -fno-exceptions -fno-rtti
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wconversion -Wdouble-promotion -Wold-style-cast -Wfloat-equal)
