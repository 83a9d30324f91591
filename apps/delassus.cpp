// delassus: 3D contact dynamics of rigid frictional spheres.
//   delassus -options_file_yaml cases/NAME.yaml [-option value ...]
#include "app/program.hpp"
#include "run/run.hpp"

static const char help[] =
    "delassus: 3D contact dynamics (Moreau-Jean) of rigid frictional spheres on PETSc.\n"
    "  delassus -options_file_yaml cases/NAME.yaml [-fc_type nsgs|...] [-log_view]\n"
    "  delassus -options_file_yaml cases/NAME.yaml -help   lists the options of that case and its solver, runs nothing\n";

int main(int argc, char **argv) { return delassus::RunProgram(argc, argv, help, delassus::RunMain); }
