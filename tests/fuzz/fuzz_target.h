#pragma once

/// @file
/// The fuzz targets' bodies, shared by the libFuzzer programs (build-fuzz/, one program per
/// target, fuzz_main.cc) and by reflex_fuzz_regression_test (every build), which replays the
/// seed corpus and every crash input found so far through the same code.
///
/// A body gets one input as bytes. It must return normally when the parser accepts the input or
/// rejects it with a clean Reflex error (reflex::ModelError or reflex::InputError whose message
/// names the source and has the `<source>[:<line>]: error: ...` form); anything else (another
/// exception type, a malformed message, a broken round trip, a crash, a sanitizer report) is a
/// bug in the parser.

#include <exception>
#include <map>
#include <string>

namespace reflex::fuzz {

using Body = void (*)(const std::string& input);

/// The registered bodies by target name (REFLEX_FUZZ_TARGET registers them).
inline std::map<std::string, Body>& Registry() {
  static std::map<std::string, Body> registry;
  return registry;
}

struct Registrar {
  Registrar(const char* name, Body body) { Registry().emplace(name, body); }
};

/// Throws std::logic_error unless @p error's message starts with @p source and, if
/// @p error_form, contains ": error: " (the form of every parser message).
void ExpectCleanError(const std::exception& error, const std::string& source,
                      bool error_form = true);

/// Throws std::logic_error with @p what (a property of the parser does not hold).
[[noreturn]] void Violated(const std::string& what);

}  // namespace reflex::fuzz

/// Defines and registers the body of fuzz target `name` (a parameter `input` of type
/// const std::string&).
#define REFLEX_FUZZ_TARGET(name)                                                               \
  static void ReflexFuzzBody_##name(const std::string& input);                                 \
  static const ::reflex::fuzz::Registrar reflex_fuzz_registrar_##name(#name,                   \
                                                                      &ReflexFuzzBody_##name); \
  static void ReflexFuzzBody_##name(const std::string& input)
