// Fuzz target qp_file: the reflex-qp replay format reader (ParseQpText, what ReadQpFile does
// after reading the file) and its round trip through FormatQpText.

#include <string>

#include "engine/qp_file.h"
#include "ik/errors.h"
#include "tests/fuzz/fuzz_target.h"

REFLEX_FUZZ_TARGET(qp_file) {
  const std::string source = "fuzz.qp";
  reflex::ik::qp::QpProblem problem;
  try {
    problem = reflex::engine::ParseQpText(input, source);
  } catch (const reflex::InputError& e) {
    reflex::fuzz::ExpectCleanError(e, source);
    return;
  }
  // What is read is written back with 17 digits, and that text reads back to itself.
  const std::string text = reflex::engine::FormatQpText(problem);
  const std::string again = reflex::engine::FormatQpText(reflex::engine::ParseQpText(text, source));
  if (again != text) reflex::fuzz::Violated("the formatted problem does not read back to itself");
}
