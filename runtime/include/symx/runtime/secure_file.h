// Opening a file that only root or the current user could have put there, the
// way ssh checks authorized_keys: the file is opened once, the open descriptor
// is checked, and every folder from the file up to / is checked both along the
// path as given (through any symlink) and along its resolved target.
#pragma once

#include <string>

namespace symx {

struct TrustedFile {
  int fd = -1;            // O_RDONLY|O_CLOEXEC; the caller owns it
  std::string real_path;  // the resolved target
  std::string error;      // set (and fd == -1) when refused: one line naming the culprit and the fix
};

// `what` names the file in messages ("plugin file"). The descriptor is
// a regular file owned by root or the effective uid and not writable by its
// group or others; every folder on both chains is owned by root or the
// effective uid and not writable by others unless sticky (like /tmp).
TrustedFile OpenTrustedFile(const std::string& path, const std::string& what);

}  // namespace symx
