// libFuzzer's entry point for one fuzz target: the program links fuzz_target.cc, this file and
// exactly one <target>_fuzz.cc, whose body is the only one registered.

#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const reflex::fuzz::Body body = reflex::fuzz::Registry().begin()->second;
  body(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
