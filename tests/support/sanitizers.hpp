#pragma once
// Which sanitizer a test is compiled under, for GCC (__SANITIZE_ADDRESS__, __SANITIZE_THREAD__)
// and clang (__has_feature): SPOOFGUARD_ADDRESS_SANITIZER and SPOOFGUARD_THREAD_SANITIZER are
// defined to 1 when it is on, and left undefined otherwise.
#if defined(__SANITIZE_ADDRESS__)
#define SPOOFGUARD_ADDRESS_SANITIZER 1
#endif
#if defined(__SANITIZE_THREAD__)
#define SPOOFGUARD_THREAD_SANITIZER 1
#endif
#if defined(__has_feature)
#if __has_feature(address_sanitizer) && !defined(SPOOFGUARD_ADDRESS_SANITIZER)
#define SPOOFGUARD_ADDRESS_SANITIZER 1
#endif
#if __has_feature(thread_sanitizer) && !defined(SPOOFGUARD_THREAD_SANITIZER)
#define SPOOFGUARD_THREAD_SANITIZER 1
#endif
#endif
