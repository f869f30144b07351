#pragma once

/// @file
/// Writing a whole file so that no reader ever sees half of it: the content goes to a temporary
/// file beside the target, which is then renamed over it (atomic on POSIX file systems). And
/// copying a folder tree so that a signal arriving meanwhile does not fail the copy.

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include <sys/stat.h>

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

namespace detail {

inline std::filesystem::filesystem_error CopyError(const std::filesystem::path& from,
                                                   const std::filesystem::path& to, int error) {
  return std::filesystem::filesystem_error("cannot copy", from, to,
                                           std::error_code(error, std::generic_category()));
}

/// Copies the regular file `from` to the new file `to` (with `from`'s permission bits), each
/// open, read and write started again or resumed where it stopped when a signal interrupts it.
inline void CopyFileResumingInterruptions(const std::filesystem::path& from,
                                          const std::filesystem::path& to) {
  int in;
  do in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  while (in < 0 && errno == EINTR);
  if (in < 0) throw CopyError(from, to, errno);
  struct ::stat info = {};
  if (::fstat(in, &info) != 0) {
    const int error = errno;
    ::close(in);
    throw CopyError(from, to, error);
  }
  int out;
  do out = ::open(to.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, info.st_mode & 07777);
  while (out < 0 && errno == EINTR);
  if (out < 0) {
    const int error = errno;
    ::close(in);
    throw CopyError(from, to, error);
  }
  std::vector<char> buffer(1 << 16);
  int error = 0;
  for (;;) {
    const ::ssize_t got = ::read(in, buffer.data(), buffer.size());
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) error = errno;
    if (got <= 0) break;
    for (::ssize_t done = 0; done < got && error == 0;) {
      const ::ssize_t put =
          ::write(out, buffer.data() + done, static_cast<std::size_t>(got - done));
      if (put < 0 && errno != EINTR) error = errno;
      if (put > 0) done += put;
    }
    if (error != 0) break;
  }
  ::close(in);
  if (::close(out) != 0 && error == 0 && errno != EINTR) error = errno;
  if (error != 0) throw CopyError(from, to, error);
}

}  // namespace detail

/// Copies the folder tree `from` to `to` (which must not exist), as
/// `std::filesystem::copy(from, to, recursive)` does (symbolic links followed, directories with
/// their permissions, files with their permission bits), but a signal arriving meanwhile does not
/// fail it: libstdc++ copies file contents with sendfile, which a handler installed without
/// SA_RESTART (e.g. a timer's SIGALRM) interrupts with EINTR, and restarting the whole copy does
/// not converge when each attempt is likely to be interrupted. Here each file is copied by
/// read/write calls that resume where a signal stopped them.
/// Postcondition: `to` holds the whole tree, or does not exist and the error is thrown.
/// @throws std::filesystem::filesystem_error naming both paths for any failure (e.g. `from` is
/// not a folder, `to` exists, a file cannot be read or written).
inline void CopyTree(const std::filesystem::path& from, const std::filesystem::path& to) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(from, ec)) {
    throw fs::filesystem_error("cannot copy", from, to,
                               ec ? ec : std::make_error_code(std::errc::not_a_directory));
  }
  if (!fs::create_directory(to, from, ec) || ec) {
    throw fs::filesystem_error("cannot copy", from, to,
                               ec ? ec : std::make_error_code(std::errc::file_exists));
  }
  try {
    for (fs::recursive_directory_iterator it(from, fs::directory_options::follow_directory_symlink),
         end;
         it != end; ++it) {
      const fs::path target = to / it->path().lexically_relative(from);
      if (it->is_directory()) {
        fs::create_directory(target, it->path());
      } else if (it->is_regular_file()) {
        detail::CopyFileResumingInterruptions(it->path(), target);
      } else {
        fs::copy(it->path(), target);
      }
    }
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(to, ignored);
    throw;
  }
}

}  // namespace reflex::world
