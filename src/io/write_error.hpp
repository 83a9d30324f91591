// What a failed write or flush says: a full disk, a quota or a file-size limit in the words a
// user looks for ("no space left on device"), anything else as strerror.
#pragma once

#include <string>

namespace delassus {

std::string WriteErrorText(int err);

// Bytes free to an unprivileged writer on the file system holding path (-1 when unknown).
long long FreeBytes(const std::string &path);

} // namespace delassus
