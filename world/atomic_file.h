#pragma once

/// @file
/// Writing a whole file so that no reader ever sees half of it: the content goes to a temporary
/// file beside the target, which is then renamed over it (atomic on POSIX file systems).

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "ik/errors.h"

namespace reflex::world {

/// Writes `content` to `path` through `<path>.tmp.<pid>` and a rename.
/// @throws std::exception (reflex::InputError) naming the path if the file cannot be written;
/// the temporary file is removed then.
inline void WriteFileAtomically(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path temp =
      path.string() + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  std::error_code ignored;
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out) {
      std::filesystem::remove(temp, ignored);
      throw InputError(path.string() +
                       ": error: cannot write the file (is the folder writable? choose another "
                       "output folder)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ignored);
    throw InputError(path.string() + ": error: cannot replace the file: " + ec.message());
  }
}

}  // namespace reflex::world
