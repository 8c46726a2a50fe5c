#include "reldyn/experiment/run_log.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "reldyn/core/error.hpp"

namespace reldyn::experiment {

CsvLog::CsvLog(std::string path) : path_(std::move(path)), temporary_(path_ + ".partial") {}

CsvLog::~CsvLog() {
  if (out_.is_open()) {  // never ended: the run failed, keep no half-written log
    out_.close();
    std::remove(temporary_.c_str());
  }
}

void CsvLog::check() {
  if (!out_) throw Error("cannot write '" + path_ + "': " + std::strerror(errno ? errno : EIO));
}

void CsvLog::begin(const std::vector<std::string>& columns) {
  errno = 0;
  out_.open(temporary_, std::ios::trunc);
  check();
  for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
  out_ << "\n";
  check();
}

void CsvLog::row(const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out_ << ',';
    out_ << values[i];
  }
  out_ << '\n';
  check();
}

void CsvLog::end() {
  errno = 0;
  out_.close();
  check();
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    std::remove(temporary_.c_str());
    throw Error("cannot write '" + path_ + "': " + std::strerror(e));
  }
}

void MemoryLog::begin(const std::vector<std::string>& columns) {
  names_ = columns;
  columns_.assign(columns.size(), {});
}

void MemoryLog::row(const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size() && i < columns_.size(); ++i) columns_[i].push_back(values[i]);
}

}  // namespace reldyn::experiment
