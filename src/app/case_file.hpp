// Checks a YAML case file before PETSc reads it, so that a missing or malformed file is
// reported with its path, line and column (PETSc's own YAML loader only says it failed), and
// remembers the line of every option it sets for later messages.
#pragma once

#include <map>
#include <string>

namespace delassus {

struct CaseFileInfo {
  std::string path;
  std::map<std::string, int> option_line; // "world_dt" -> line in path
};

// Returns an empty string when path is a readable YAML mapping of options, else the error.
std::string CaseFileCheck(const std::string &path, CaseFileInfo *info);

// The files checked so far (for messages about options they set).
const std::map<std::string, CaseFileInfo> &CaseFilesChecked();

// "cases/x.yaml:12" for an option set by a checked case file, "" otherwise.
std::string CaseFileWhere(const std::string &option);

} // namespace delassus
