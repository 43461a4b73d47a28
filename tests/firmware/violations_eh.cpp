// Part of the violating image (violations.cpp), compiled with exceptions and RTTI: a throw and a
// typeid bring the C++ exception ABI, the unwinder and type_info into the image.
#include <typeinfo>

extern "C" int spoofguard_eh_probe(int value) {
  try {
    if (value > 3) throw value;
  } catch (int caught) {
    return typeid(caught).name()[0];
  }
  return 0;
}
