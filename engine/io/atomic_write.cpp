#include "engine/io/atomic_write.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

namespace occ {

namespace fs = std::filesystem;

namespace {

// Temporary files being written, for removal when SIGINT (Ctrl-C), SIGTERM, SIGHUP or SIGQUIT
// ends the process mid-write. The handler may only call async-signal-safe functions, so the
// paths live in fixed slots (no allocation, no lock): a slot is 0 free, 1 being filled, 2 ready.
constexpr int kPendingSlots = 32;
constexpr std::size_t kPendingPathMax = 4096;
struct PendingSlot {
  std::atomic<int> state{0};
  char path[kPendingPathMax];
};
PendingSlot pendingSlots[kPendingSlots];
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void removePendingOnSignal(int sig) {
  for (PendingSlot& s : pendingSlots)
    if (s.state.load() == 2) ::unlink(s.path);
  // SA_RESETHAND restored the default action: the process ends as the signal says (status too).
  ::raise(sig);
}

// Installed once, on the first atomic write, for the signals whose action is still the default
// (a handler or SIG_IGN someone else set, e.g. nohup's, is left alone).
void installSignalCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) ||
          old.sa_handler != SIG_DFL)
        continue;
      struct sigaction sa {};
      sa.sa_handler = removePendingOnSignal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESETHAND;
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

// Registers a temporary file for removal on a fatal signal while it exists (RAII).
class PendingFile {
 public:
  explicit PendingFile(const std::string& path) {
    if (path.size() >= kPendingPathMax) return;  // cannot happen on Linux (PATH_MAX)
    for (int i = 0; i < kPendingSlots; ++i) {
      int expected = 0;
      if (pendingSlots[i].state.compare_exchange_strong(expected, 1)) {
        std::memcpy(pendingSlots[i].path, path.c_str(), path.size() + 1);
        pendingSlots[i].state.store(2);
        slot_ = i;
        return;
      }
    }
  }
  ~PendingFile() {
    if (slot_ >= 0) pendingSlots[slot_].state.store(0);
  }
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

 private:
  int slot_ = -1;
};

}  // namespace

void writeFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmpPath)>& write) {
  static std::atomic<unsigned> counter{0};
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw FileError(path + ": directory " + dir.string() + " does not exist");
  if (fs::is_directory(target, ec)) throw FileError(path + ": is a directory");
  // A fresh name beside the target (same file system, so rename is atomic); created with
  // O_EXCL so two writers never share it, mode 0666 minus the umask like any new file.
  installSignalCleanup();
  std::string tmp;
  // From before the temporary file exists until the rename, a fatal signal removes it (the
  // target is untouched either way): registered first, so that no signal can land between its
  // creation and its registration.
  std::optional<PendingFile> pending;
  for (int attempt = 0;; ++attempt) {
    std::string name = ".";
    name += target.filename().string();
    name += ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
    tmp = (dir / name).string();
    pending.emplace(tmp);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (fd >= 0) {
      ::close(fd);
      break;
    }
    const int err = errno;
    pending.reset();  // not ours
    if (err != EEXIST || attempt > 100)
      throw FileError(path + ": cannot create a file in " + dir.string() + ": " +
                      std::strerror(err));
  }
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw FileError(path + ": cannot rename the written file into place: " + ec.message());
  }
}

}  // namespace occ
