#include "world/manipulability_reference.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "ik/errors.h"
#include "world/atomic_file.h"

namespace reflex::world {
namespace {

std::string Where(const std::string& path, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return path + ":" + std::to_string(mark.line + 1);
}

// Throws unless `node` is a YAML map (operator[] on a scalar or a list throws YAML's own error).
void ExpectMap(const std::string& path, const YAML::Node& node, const std::string& what) {
  if (!node.IsMap()) {
    throw InputError(Where(path, node) + ": error: " + what +
                     " is not a map of keys; regenerate the file with reflex_max_manipulability");
  }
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

// True if `text` is valid UTF-8 without control characters (what the writer can emit as a YAML
// scalar and read back unchanged).
bool IsPrintableUtf8(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    int length = 0;
    std::uint32_t code = 0;
    if (byte < 0x80) {
      length = 1;
      code = byte;
    } else if ((byte & 0xE0) == 0xC0) {
      length = 2;
      code = byte & 0x1F;
    } else if ((byte & 0xF0) == 0xE0) {
      length = 3;
      code = byte & 0x0F;
    } else if ((byte & 0xF8) == 0xF0) {
      length = 4;
      code = byte & 0x07;
    } else {
      return false;
    }
    if (i + length > text.size()) return false;
    for (int k = 1; k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      if ((next & 0xC0) != 0x80) return false;
      code = (code << 6) | (next & 0x3F);
    }
    constexpr std::uint32_t kMinCode[] = {0, 0, 0x80, 0x800, 0x10000};  // no overlong forms
    if (code < kMinCode[length] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF) ||
        code < 0x20 || (code >= 0x7F && code < 0xA0) || code == 0xFEFF) {
      return false;
    }
    i += length;
  }
  return true;
}

std::string GetName(const std::string& path, const YAML::Node& parent, const char* key) {
  std::string value = Get<std::string>(path, parent, key);
  if (!IsPrintableUtf8(value)) {
    throw InputError(Where(path, parent[key]) + ": error: key '" + key +
                     "' holds a control character or invalid UTF-8");
  }
  return value;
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
  ExpectMap(path, root, "the file");
  ManipulabilityReference ref;
  ref.urdf = GetName(path, root, "urdf");
  ref.base_link = GetName(path, root, "base_link");
  ref.tip_link = GetName(path, root, "tip_link");
  ref.seed = Get<std::uint64_t>(path, root, "seed");
  ref.starts = Get<int>(path, root, "starts");
  ref.max_iterations = Get<int>(path, root, "max_iterations");
  const YAML::Node list = root["estimates"];
  if (!list || !list.IsSequence()) {
    throw InputError(Where(path, root) + ": error: 'estimates' must be a list");
  }
  for (const YAML::Node& item : list) {
    ExpectMap(path, item, "an item of 'estimates'");
    ManipulabilityEstimate e;
    e.rows = GetName(path, item, "rows");
    e.m_max = Get<double>(path, item, "m_max");
    e.q_best = Get<std::vector<double>>(path, item, "q_best");
    if (!(e.m_max > 0.0) || !std::isfinite(e.m_max)) {
      throw InputError(Where(path, item) + ": error: m_max must be positive and finite");
    }
    for (const double q : e.q_best) {
      if (!std::isfinite(q)) {
        throw InputError(Where(path, item) + ": error: q_best must hold finite numbers");
      }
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
