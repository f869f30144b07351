#include "world/manipulability_reference.h"

#include <yaml-cpp/yaml.h>

#include "ik/errors.h"
#include "world/atomic_file.h"

namespace reflex::world {
namespace {

std::string Where(const std::string& path, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return path + ":" + std::to_string(mark.line + 1);
}

template <typename T>
T Get(const std::string& path, const YAML::Node& parent, const char* key) {
  const YAML::Node node = parent[key];
  if (!node) {
    throw InputError(Where(path, parent) + ": error: missing key '" + key +
                     "'; regenerate the file with reflex_max_manipulability");
  }
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(Where(path, node) + ": error: key '" + key + "' has the wrong type");
  }
}

}  // namespace

const ManipulabilityEstimate& ManipulabilityReference::Find(const std::string& rows) const {
  for (const auto& e : estimates) {
    if (e.rows == rows) return e;
  }
  throw InputError("manipulability reference for " + base_link + " -> " + tip_link +
                   " has no estimate for rows '" + rows +
                   "'; regenerate it with reflex_max_manipulability");
}

ManipulabilityReference ReadManipulabilityReference(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": error: cannot read the manipulability reference file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": error: " + e.msg);
  }
  ManipulabilityReference ref;
  ref.urdf = Get<std::string>(path, root, "urdf");
  ref.base_link = Get<std::string>(path, root, "base_link");
  ref.tip_link = Get<std::string>(path, root, "tip_link");
  ref.seed = Get<std::uint64_t>(path, root, "seed");
  ref.starts = Get<int>(path, root, "starts");
  ref.max_iterations = Get<int>(path, root, "max_iterations");
  const YAML::Node list = root["estimates"];
  if (!list || !list.IsSequence()) {
    throw InputError(Where(path, root) + ": error: 'estimates' must be a list");
  }
  for (const YAML::Node& item : list) {
    ManipulabilityEstimate e;
    e.rows = Get<std::string>(path, item, "rows");
    e.m_max = Get<double>(path, item, "m_max");
    e.q_best = Get<std::vector<double>>(path, item, "q_best");
    if (!(e.m_max > 0.0)) {
      throw InputError(Where(path, item) + ": error: m_max must be positive");
    }
    ref.estimates.push_back(e);
  }
  return ref;
}

void WriteManipulabilityReference(const std::string& path, const ManipulabilityReference& ref) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("Written by reflex_max_manipulability; regenerate rather than edit.");
  out << YAML::BeginMap;
  out << YAML::Key << "urdf" << YAML::Value << ref.urdf;
  out << YAML::Key << "base_link" << YAML::Value << ref.base_link;
  out << YAML::Key << "tip_link" << YAML::Value << ref.tip_link;
  out << YAML::Key << "seed" << YAML::Value << ref.seed;
  out << YAML::Key << "starts" << YAML::Value << ref.starts;
  out << YAML::Key << "max_iterations" << YAML::Value << ref.max_iterations;
  out << YAML::Key << "estimates" << YAML::Value << YAML::BeginSeq;
  for (const auto& e : ref.estimates) {
    out << YAML::BeginMap;
    out << YAML::Key << "rows" << YAML::Value << e.rows;
    out << YAML::Key << "m_max" << YAML::Value << e.m_max;
    out << YAML::Key << "q_best" << YAML::Value << YAML::Flow << e.q_best;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  WriteFileAtomically(path, std::string(out.c_str()) + "\n");
}

}  // namespace reflex::world
