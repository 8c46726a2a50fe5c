/// @file
/// The thread that drains a SpscRing into a CSV file, off the real-time path: the loop pushes
/// records, this thread formats and writes them. It polls (sleeps while the ring is empty) so the
/// producer never has to wake it: no lock, no syscall on the producer's side.
#pragma once

#include <atomic>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#include "reldyn/core/error.hpp"
#include "reldyn/robot_io/spsc_ring.hpp"

namespace reldyn::robot {

template <class T>
class LogWriter {
 public:
  /// Writes one CSV row (with its newline) for a record.
  using RowWriter = void (*)(std::FILE* file, const T& record);

  /// Opens `path` (truncating it), writes `header_line` (without newline) and starts the thread.
  /// Throws reldyn::Error when the file cannot be opened.
  LogWriter(SpscRing<T>& ring, const std::string& path, const std::string& header_line, RowWriter write_row,
            std::chrono::milliseconds idle_sleep = std::chrono::milliseconds(2))
      : ring_(ring), write_row_(write_row), idle_sleep_(idle_sleep), file_(std::fopen(path.c_str(), "w")) {
    if (!file_) throw Error("cannot open log file '" + path + "': " + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
    std::fprintf(file_, "%s\n", header_line.c_str());
    thread_ = std::thread([this] { run(); });
  }
  ~LogWriter() { stop(); }
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Writes what is left in the ring, closes the file and joins the thread. Idempotent. Call it
  /// after the producer has stopped pushing, or later records may be left in the ring.
  void stop() {
    if (!file_) return;
    stopping_.store(true, std::memory_order_release);
    thread_.join();
    drain();
    const bool write_error = std::ferror(file_) != 0;
    const bool close_error = std::fclose(file_) != 0;  ///< flushes the last rows
    failed_ = write_error || close_error;
    file_ = nullptr;
  }

  /// Rows written so far, and whether any write failed (disk full, ...). Read after stop().
  std::uint64_t rows() const { return rows_.load(std::memory_order_relaxed); }
  bool failed() const { return failed_; }

 private:
  void run() {
    while (!stopping_.load(std::memory_order_acquire)) {
      if (!drain()) std::this_thread::sleep_for(idle_sleep_);
    }
  }
  /// Writes every record in the ring; true when there was any.
  bool drain() {
    T record;
    bool any = false;
    while (ring_.try_pop(record)) {
      write_row_(file_, record);
      rows_.fetch_add(1, std::memory_order_relaxed);
      any = true;
    }
    return any;
  }

  SpscRing<T>& ring_;
  RowWriter write_row_;
  std::chrono::milliseconds idle_sleep_;
  std::FILE* file_;
  std::atomic<bool> stopping_{false};
  std::atomic<std::uint64_t> rows_{0};
  bool failed_ = false;
  std::thread thread_;
};

}  // namespace reldyn::robot
