# Tests for common/: the number formatter against printf and under a comma-decimal locale.
spoofguard_add_test(common_number_text_test SOURCES number_text_test.cpp LIBS spoofguard::common)
