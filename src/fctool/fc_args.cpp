#include "fctool/fc_args.hpp"

#include <cstring>

namespace delassus {

std::vector<std::string> SplitList(const std::string &s) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at <= s.size()) {
    size_t end = s.find(',', at);
    if (end == std::string::npos) end = s.size();
    if (end > at) out.push_back(s.substr(at, end - at));
    at = end + 1;
  }
  return out;
}

void MergeListOption(int *argc, char ***argv, const char *name, std::vector<std::string> *storage,
                     std::vector<char *> *args) {
  std::vector<std::string> kept, values;
  bool found = false;
  for (int k = 0; k < *argc; k++) {
    if (k > 0 && std::strcmp((*argv)[k], name) == 0) {
      found = true;
      while (k + 1 < *argc && (*argv)[k + 1][0] != '-') values.push_back((*argv)[++k]);
      continue;
    }
    kept.push_back((*argv)[k]);
  }
  if (!found) return;
  std::string joined;
  for (const std::string &v : values) joined += (joined.empty() ? "" : ",") + v;
  kept.push_back(name);
  if (!joined.empty()) kept.push_back(joined);
  *storage = kept;
  args->clear();
  for (std::string &s : *storage) args->push_back(s.data());
  args->push_back(nullptr);
  *argc = (int)storage->size();
  *argv = args->data();
}

} // namespace delassus
