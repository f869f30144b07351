#pragma once

/// @file
/// The stored estimate of a chain's maximum manipulability (assets/<robot>/*_manipulability.yaml),
/// which scenarios use to report m normalised as the paper does. Written by the
/// reflex_max_manipulability command.

#include <cstdint>
#include <string>
#include <vector>

namespace reflex::world {

struct ManipulabilityEstimate {
  std::string rows;  ///< "all", "translation" or "rotation".
  double m_max = 0.0;
  std::vector<double> q_best;
};

struct ManipulabilityReference {
  std::string urdf;  ///< URDF file name, relative to the reference file's folder.
  std::string base_link;
  std::string tip_link;
  std::uint64_t seed = 0;
  int starts = 0;
  int max_iterations = 0;
  std::vector<ManipulabilityEstimate> estimates;

  /// The estimate for `rows`. @throws std::exception (reflex::InputError) if there is none.
  const ManipulabilityEstimate& Find(const std::string& rows) const;
};

/// @throws std::exception (reflex::InputError) naming the file and key if the file is missing or
/// malformed.
ManipulabilityReference ReadManipulabilityReference(const std::string& path);

/// Writes through a temporary file and a rename, so a reader never sees half a file.
/// @throws std::exception (reflex::InputError) if the file cannot be written.
void WriteManipulabilityReference(const std::string& path, const ManipulabilityReference& ref);

}  // namespace reflex::world
