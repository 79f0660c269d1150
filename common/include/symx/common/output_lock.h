// An exclusive lock on a results folder (flock on <folder>/.lock), held for
// the whole run, so that two runs never write one folder. The lock file
// names its holder: pid and command line.
#pragma once

#include <string>

namespace symx {

class OutputLock {
 public:
  // Creates the folder if needed and takes the lock without waiting. Throws
  // std::runtime_error "<folder>: in use by another run (pid N: command)" if another
  // process holds it.
  explicit OutputLock(const std::string& folder);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace symx
