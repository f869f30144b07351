#pragma once

/// @file
/// Writing a whole file so that no reader ever sees half of it: the content goes to a temporary
/// file beside the target, which is then renamed over it (atomic on POSIX file systems). And
/// copying a folder tree so that a signal arriving meanwhile does not fail the copy.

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

/// Copies the folder tree `from` to `to` (which must not exist), as
/// `std::filesystem::copy(from, to, recursive)` does, but starts again when a system call was
/// interrupted by a signal (EINTR: libstdc++ copies file contents with sendfile, which a handler
/// installed without SA_RESTART interrupts, e.g. a timer's SIGALRM), up to 20 times.
/// Postcondition: `to` holds the whole tree, or does not exist and the error is thrown.
/// @throws std::filesystem::filesystem_error for any other failure, or after 20 interruptions.
inline void CopyTree(const std::filesystem::path& from, const std::filesystem::path& to) {
  for (int attempt = 1;; ++attempt) {
    std::error_code ec;
    std::filesystem::copy(from, to, std::filesystem::copy_options::recursive, ec);
    if (!ec) return;
    std::error_code ignored;
    std::filesystem::remove_all(to, ignored);
    if (ec != std::errc::interrupted || attempt == 20) {
      throw std::filesystem::filesystem_error("cannot copy", from, to, ec);
    }
  }
}

}  // namespace reflex::world
