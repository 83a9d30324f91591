// Command-line list options given several times or with several values
// (delassus-fc -fc_file a.hdf5 -fc_file b.hdf5, or -fc_file dir/*.hdf5 from the shell):
// PETSc keeps only the last value of a repeated option, so they are merged into one
// comma list before PetscInitialize sees the arguments.
#pragma once

#include <string>
#include <vector>

namespace delassus {

// Rewrites argc/argv (pointing into *storage, which must outlive them) so that every
// "name v1 [v2 ...]" occurrence becomes a single "name v1,v2,...".
void MergeListOption(int *argc, char ***argv, const char *name, std::vector<std::string> *storage,
                     std::vector<char *> *args);

// Splits a comma list, dropping empty items.
std::vector<std::string> SplitList(const std::string &s);

} // namespace delassus
