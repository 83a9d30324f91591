#include "io/write_error.hpp"

#include <sys/statvfs.h>

#include <cerrno>
#include <cstring>

namespace delassus {

std::string WriteErrorText(int err) {
  switch (err) {
  case ENOSPC: return "no space left on device";
  case EDQUOT: return "no space left on device (disk quota exceeded)";
  case EFBIG: return "no space left on device (file too large: a file-size limit, ulimit -f)";
  default: return std::strerror(err);
  }
}

long long FreeBytes(const std::string &path) {
  struct statvfs s;
  if (statvfs(path.c_str(), &s) != 0) return -1;
  return (long long)s.f_bavail * (long long)s.f_frsize;
}

} // namespace delassus
