#pragma once

/// @file
/// MP4 videos of runs: rendered frames piped, raw, into an ffmpeg child process that encodes them
/// as H.264 (yuv420p, +faststart, one thread, bit-exact: the same frames give the same file).
///
/// No frame ever touches the disk: the RGBA bytes go to ffmpeg's standard input. The file is
/// written under a temporary name (`<path>.tmp.<pid>`, which RemoveLeftovers removes if the
/// process is killed) and renamed to `path` only when ffmpeg exited 0, so a failure leaves nothing
/// half-written. ffmpeg is started with posix_spawn and an argument vector: no shell, so the path
/// may hold spaces, quotes or any other character.

#include <filesystem>
#include <stdexcept>
#include <string>

#include <sys/types.h>

#include "render/image.h"

namespace reflex::scenarios {

/// The video could not be made (no ffmpeg, ffmpeg failed or died). The message says why, with
/// ffmpeg's last lines of standard error, and the fix.
class VideoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The ffmpeg program: $REFLEX_FFMPEG when set and not empty (a path, used as given; for tests
/// and for an ffmpeg outside PATH), otherwise `ffmpeg` on PATH.
/// @throws VideoError naming the Debian package and the apt-get fix when there is none, or
/// REFLEX_FFMPEG when it does not name an executable file.
std::filesystem::path FindFfmpeg();

/// One MP4 being encoded. Not copyable; one thread at a time.
class Mp4Writer {
 public:
  /// Starts ffmpeg for frames of width × height pixels (both even, as yuv420p needs) at `fps`
  /// frames per second (> 0).
  /// @throws VideoError if ffmpeg is missing (FindFfmpeg) or cannot be started;
  /// std::invalid_argument for an odd or non-positive size or a bad frame rate.
  Mp4Writer(std::filesystem::path path, int width, int height, double fps);
  /// Without Finish(): stops ffmpeg (SIGKILL) and removes the temporary file.
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  /// Sends one frame (its size must be the writer's).
  /// @throws VideoError if ffmpeg has exited (its message); std::invalid_argument for a frame of
  /// another size.
  void Add(const render::Image& frame);
  /// Ends the stream, waits for ffmpeg and renames the file into place.
  /// @throws VideoError if ffmpeg did not exit 0 (its message) or the file cannot be renamed;
  /// the temporary file is removed then.
  void Finish();

  int frames() const { return frames_; }

 private:
  [[noreturn]] void Fail(const std::string& what);
  void Stop();
  std::string StderrTail() const;

  std::filesystem::path path_, temp_;
  int width_, height_;
  int frames_ = 0;
  int stdin_fd_ = -1;  ///< The write end of ffmpeg's standard input.
  int log_fd_ = -1;    ///< ffmpeg's standard output and error (an unlinked file).
  pid_t pid_ = -1;
};

}  // namespace reflex::scenarios
