// delassus-fc: solve FCLIB local frictional-contact problems with any registered solver.
//   delassus-fc -fc_file P.hdf5 [-fc_file Q.hdf5 ... | -fc_file P.hdf5,Q.hdf5] -fc_type nsgs
//               [-fc_rtol 1e-8 -fc_monitor -fc_json -fc_write_solution S.hdf5 ...]
#include "app/program.hpp"
#include "fctool/fc_app.hpp"
#include "fctool/fc_args.hpp"

#include "app/program.hpp"

static const char help[] =
    "delassus-fc: solve FCLIB local frictional-contact problems (u = W r + q, Coulomb/De Saxce).\n"
    "  delassus-fc -fc_file P.hdf5 [-fc_file Q.hdf5 ...] [-fc_type nsgs|...] [-fc_rtol 1e-8] [-fc_monitor]\n"
    "              [-fc_json] [-fc_write_solution S.hdf5|{name}.sol.hdf5] [-fc_history_file H.csv]\n"
    "              [-fc_guess none|guess|solution] [-fc_evaluate_only] [-fc_list_types]\n"
    "  Starts from r = 0 unless -fc_guess is given. Runs under mpiexec (W distributed by contact rows).\n";

int main(int argc, char **argv) {
  std::vector<std::string> storage;
  std::vector<char *> args;
  delassus::MergeListOption(&argc, &argv, "-fc_file", &storage, &args);
  return delassus::RunProgram(argc, argv, help, delassus::RunDelassusFC);
}
