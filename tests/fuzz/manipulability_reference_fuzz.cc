// Fuzz target manipulability_reference: the stored maximum-manipulability YAML
// (ReadManipulabilityReference; it takes a path, so each input goes through a scratch file) and
// its round trip through WriteManipulabilityReference.

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "ik/errors.h"
#include "tests/fuzz/fuzz_target.h"
#include "world/manipulability_reference.h"

namespace {

// A scratch file of this process (fuzz targets run one input at a time), in memory when /dev/shm
// exists: on a disk the writes cost ten times the parse.
std::string ScratchPath(const char* what) {
  static const std::string folder = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return folder + "/reflex_fuzz_manipulability_" + std::to_string(getpid()) + "_" + what + ".yaml";
}

// The first field in which a and b differ, or "" if none does.
std::string Difference(const reflex::world::ManipulabilityReference& a,
                       const reflex::world::ManipulabilityReference& b) {
  if (a.urdf != b.urdf) return "urdf";
  if (a.base_link != b.base_link) return "base_link";
  if (a.tip_link != b.tip_link) return "tip_link";
  if (a.seed != b.seed) return "seed";
  if (a.starts != b.starts) return "starts";
  if (a.max_iterations != b.max_iterations) return "max_iterations";
  if (a.estimates.size() != b.estimates.size()) return "the number of estimates";
  for (std::size_t i = 0; i < a.estimates.size(); ++i) {
    const auto& x = a.estimates[i];
    const auto& y = b.estimates[i];
    if (x.rows != y.rows) return "rows";
    if (x.m_max != y.m_max) return "m_max";
    if (x.q_best != y.q_best) return "q_best";
  }
  return "";
}

}  // namespace

REFLEX_FUZZ_TARGET(manipulability_reference) {
  const std::string path = ScratchPath("in");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << input;
    if (!out) reflex::fuzz::Violated("cannot write the scratch file " + path);
  }
  reflex::world::ManipulabilityReference reference;
  try {
    reference = reflex::world::ReadManipulabilityReference(path);
  } catch (const reflex::InputError& e) {
    reflex::fuzz::ExpectCleanError(e, path);
    std::remove(path.c_str());
    return;
  }
  std::remove(path.c_str());
  // What is read is written back and reads back to the same values.
  const std::string copy = ScratchPath("copy");
  reflex::world::WriteManipulabilityReference(copy, reference);
  const reflex::world::ManipulabilityReference again =
      reflex::world::ReadManipulabilityReference(copy);
  std::remove(copy.c_str());
  const std::string difference = Difference(reference, again);
  if (!difference.empty()) {
    reflex::fuzz::Violated("the written reference reads back with another " + difference);
  }
}
