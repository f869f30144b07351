#include "scenarios/video_encoder.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <system_error>
#include <vector>

#include <sys/stat.h>
#include <sys/wait.h>

extern char** environ;

namespace reflex::scenarios {
namespace {

namespace fs = std::filesystem;

bool Executable(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

std::string Errno(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

// Writes all of `data` to `fd`. False with errno set on an error; EPIPE (the reader has exited)
// comes back as an error, not as a SIGPIPE that would end the whole process: the signal is
// blocked in this thread during the write, and a SIGPIPE raised by it is consumed.
bool WriteAll(int fd, const std::uint8_t* data, std::size_t size) {
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  sigset_t pending;
  sigpending(&pending);
  const bool was_pending = sigismember(&pending, SIGPIPE) == 1;
  bool ok = true;
  int error = 0;
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      ok = false;
      error = errno;
      break;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  if (!ok && error == EPIPE && !was_pending) {
    const timespec zero{0, 0};
    while (sigtimedwait(&pipe_set, nullptr, &zero) < 0 && errno == EINTR) {
    }
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  errno = error;
  return ok;
}

// waitpid without EINTR; the raw status, or -1.
int Wait(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

std::string DescribeStatus(int status) {
  if (status == -1) return "could not be waited for";
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "ended with wait status " + std::to_string(status);
}

}  // namespace

fs::path FindFfmpeg() {
  if (const char* override_path = std::getenv("REFLEX_FFMPEG");
      override_path != nullptr && *override_path != '\0') {
    if (!Executable(override_path)) {
      throw VideoError("REFLEX_FFMPEG=" + std::string(override_path) +
                       " is not an executable file, so no video.mp4 was made. Fix: unset "
                       "REFLEX_FFMPEG to use ffmpeg from PATH, or point it at the ffmpeg program");
    }
    return override_path;
  }
  if (const char* path = std::getenv("PATH"); path != nullptr) {
    std::stringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
      if (dir.empty()) continue;
      const fs::path candidate = fs::path(dir) / "ffmpeg";
      if (Executable(candidate)) return candidate;
    }
  }
  throw VideoError(
      "ffmpeg is not installed (no ffmpeg on PATH), so no video.mp4 was made. Fix: install the "
      "Debian package ffmpeg (sudo apt-get install ffmpeg; ./reflex.sh suite installs it, it is in "
      "SUITE_PACKAGES), or set REFLEX_FFMPEG to the ffmpeg program");
}

Mp4Writer::Mp4Writer(fs::path path, int width, int height, double fps)
    : path_(std::move(path)), width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    throw std::invalid_argument("Mp4Writer: the frame size " + std::to_string(width) + " x " +
                                std::to_string(height) + " is not positive and even");
  }
  if (!(fps > 0.0) || fps > 1000.0) {
    throw std::invalid_argument("Mp4Writer: the frame rate must be in (0, 1000]");
  }
  const fs::path ffmpeg = FindFfmpeg();
  temp_ = path_.string() + ".tmp." + std::to_string(static_cast<long>(::getpid()));

  // ffmpeg's messages go to an unlinked file (a pipe could fill up and block ffmpeg while this
  // thread blocks writing frames). Every descriptor is close-on-exec, so that the ffmpeg of
  // another worker thread inherits none of them (an inherited write end would keep this
  // ffmpeg's input open for ever).
  const fs::path folder = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  std::string log_template = (folder / ".ffmpeg-log-XXXXXX").string();
  std::vector<char> log_name(log_template.begin(), log_template.end());
  log_name.push_back('\0');
  log_fd_ = ::mkostemp(log_name.data(), O_CLOEXEC);
  if (log_fd_ < 0)
    throw VideoError(path_.filename().string() + ": " + Errno("cannot create a file"));
  ::unlink(log_name.data());
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    ::close(log_fd_);
    throw VideoError(path_.filename().string() + ": " + Errno("cannot create a pipe for ffmpeg"));
  }

  char size[32], rate[32];
  std::snprintf(size, sizeof(size), "%dx%d", width, height);
  std::snprintf(rate, sizeof(rate), "%.10g", fps);
  // Raw RGBA in; H.264 out in yuv420p (what browsers play), the index at the front
  // (+faststart: playback starts before the whole file is loaded), one encoder thread and
  // bit-exact muxing (no version string), so that the file depends only on the frames. "file:"
  // keeps ffmpeg from reading a protocol or an option out of the path.
  const std::string output = "file:" + temp_.string();
  std::vector<std::string> args = {ffmpeg.string(),
                                   "-hide_banner",
                                   "-nostats",
                                   "-loglevel",
                                   "error",
                                   "-f",
                                   "rawvideo",
                                   "-pixel_format",
                                   "rgba",
                                   "-video_size",
                                   size,
                                   "-framerate",
                                   rate,
                                   "-i",
                                   "pipe:0",
                                   "-an",
                                   "-c:v",
                                   "libx264",
                                   "-preset",
                                   "medium",
                                   "-crf",
                                   "23",
                                   "-threads",
                                   "1",
                                   "-pix_fmt",
                                   "yuv420p",
                                   "-movflags",
                                   "+faststart",
                                   "-fflags",
                                   "+bitexact",
                                   "-flags:v",
                                   "+bitexact",
                                   "-map_metadata",
                                   "-1",
                                   "-f",
                                   "mp4",
                                   "-y",
                                   output};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd_, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd_, STDERR_FILENO);
  // The child starts with no blocked signal and SIGPIPE at its default, whatever this thread has.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  const int spawned = ::posix_spawn(&pid_, ffmpeg.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(pipe_fds[0]);
  stdin_fd_ = pipe_fds[1];
  if (spawned != 0) {
    pid_ = -1;
    ::close(stdin_fd_);
    ::close(log_fd_);
    throw VideoError(path_.filename().string() + ": cannot start " + ffmpeg.string() + ": " +
                     std::strerror(spawned) + ". No video.mp4 was made");
  }
}

Mp4Writer::~Mp4Writer() {
  Stop();
  if (log_fd_ >= 0) ::close(log_fd_);
}

void Mp4Writer::Stop() {
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
  stdin_fd_ = -1;
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    Wait(pid_);
    pid_ = -1;
  }
  std::error_code ignored;
  fs::remove(temp_, ignored);
}

std::string Mp4Writer::StderrTail() const {
  if (log_fd_ < 0) return {};
  constexpr off_t kTail = 1500;
  const off_t end = ::lseek(log_fd_, 0, SEEK_END);
  if (end <= 0) return {};
  const off_t start = end > kTail ? end - kTail : 0;
  std::string text(static_cast<std::size_t>(end - start), '\0');
  const ssize_t n = ::pread(log_fd_, text.data(), text.size(), start);
  text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';  // one line in a note
  }
  return (start > 0 ? "..." : "") + text;
}

void Mp4Writer::Fail(const std::string& what) {
  // Reap ffmpeg first (it may still be writing its message), then read its message.
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
  stdin_fd_ = -1;
  std::string status;
  if (pid_ > 0) {
    status = DescribeStatus(Wait(pid_));
    pid_ = -1;
  }
  const std::string tail = StderrTail();
  Stop();
  throw VideoError(path_.filename().string() + ": " + what +
                   (status.empty() ? "" : " (ffmpeg " + status + ")") +
                   (tail.empty() ? "" : "; ffmpeg said: " + tail) +
                   ". No video.mp4 was made; the run's other files are unaffected");
}

void Mp4Writer::Add(const render::Image& frame) {
  if (frame.width != width_ || frame.height != height_ ||
      frame.rgba.size() != static_cast<std::size_t>(width_) * height_ * 4) {
    throw std::invalid_argument("Mp4Writer: a frame of " + std::to_string(frame.width) + " x " +
                                std::to_string(frame.height) + " pixels in a video of " +
                                std::to_string(width_) + " x " + std::to_string(height_));
  }
  if (stdin_fd_ < 0)
    throw VideoError(path_.filename().string() + ": the video is already finished");
  if (!WriteAll(stdin_fd_, frame.rgba.data(), frame.rgba.size())) {
    Fail(Errno("ffmpeg stopped reading frames"));
  }
  ++frames_;
}

void Mp4Writer::Finish() {
  if (pid_ <= 0) throw VideoError(path_.filename().string() + ": the video is already finished");
  ::close(stdin_fd_);
  stdin_fd_ = -1;
  const int status = Wait(pid_);
  pid_ = -1;
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string tail = StderrTail();
    Stop();
    throw VideoError(path_.filename().string() + ": ffmpeg " + DescribeStatus(status) +
                     (tail.empty() ? "" : "; ffmpeg said: " + tail) +
                     ". No video.mp4 was made; the run's other files are unaffected");
  }
  std::error_code ec;
  if (!fs::is_regular_file(temp_, ec) || fs::file_size(temp_, ec) == 0) {
    Stop();
    throw VideoError(path_.filename().string() + ": ffmpeg exited 0 but wrote no file");
  }
  fs::rename(temp_, path_, ec);
  if (ec) {
    Stop();
    throw VideoError(path_.filename().string() +
                     ": cannot move the video into place: " + ec.message());
  }
}

}  // namespace reflex::scenarios
