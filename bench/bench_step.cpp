// Time per stage of a step on dense packings: detection, H + W assembly, and one MatMult with
// W, measured side by side in one run so the ratio (detection + assembly) / MatMult and the
// time per contact are comparable across N on a shared, noisy machine.
//   bench_step [-n 2000,10000,50000] [-reps 5] [-shuffle]
#include "engine/assemble.hpp"
#include "engine/detect.hpp"
#include "app/program.hpp"

#include <algorithm>
#include <random>
#include <vector>

using namespace delassus;

namespace {

// A jittered simple-cubic lattice with spacing 2 <R> (radii uniform in [0.8, 1] mm): each grain
// touches or nearly touches its lattice neighbours, as in a dense packing, with a bottom plane,
// side walls, a piston and periodic y like the split-bottom cell.
// shuffle: number the grains in random order, as a random-insertion (gas) preparation does,
// instead of lattice order (which keeps neighbours close in memory).
World MakePacking(PetscInt n, unsigned seed, bool shuffle) {
  World w;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const double h = 1.8e-3;
  const int nx = std::max(2, (int)std::round(std::cbrt(2.0 * n))), ny = std::max(2, (int)std::round(std::cbrt(n / 4.0)));
  const int nz = (int)((n + nx * ny - 1) / (nx * ny));
  w.par.periodic_y = true;
  w.par.y_lo = 0;
  w.par.y_hi = ny * h;
  w.par.alert = 0.1;
  w.par.dt = 1e-4;
  std::vector<std::pair<Vec3, double>> grains; // centre, radius
  for (int k = 0; k < nz; k++)
    for (int j = 0; j < ny; j++)
      for (int i = 0; i < nx && (PetscInt)grains.size() < n; i++) {
        const Vec3 x((i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h);
        const Vec3 jitter = 5e-5 * Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5);
        grains.push_back({x + jitter, 1e-3 * (0.8 + 0.2 * U(rng))});
      }
  if (shuffle) std::shuffle(grains.begin(), grains.end(), rng);
  for (const auto &[x, r] : grains) w.s.add(x, r, 2400, BodyKind::mobile);
  Plane bottom, left, right;
  bottom.normal = Vec3::UnitZ(), bottom.mu = 0.2;
  left.normal = Vec3::UnitX(), left.mu = 0.2;
  right.point = Vec3(nx * h, 0, 0), right.normal = -Vec3::UnitX(), right.mu = 0.2;
  w.planes = {bottom, left, right};
  w.piston.active = true;
  w.piston.z = nz * h;
  w.piston.mass = 1e-2;
  w.numberDofs();
  return w;
}

template <class F> double MinSeconds(int reps, F &&f) {
  double best = 1e300;
  for (int r = 0; r < reps; r++) {
    const double t0 = MPI_Wtime();
    f();
    best = std::min(best, MPI_Wtime() - t0);
  }
  return best;
}

PetscErrorCode Bench() {
  PetscInt ns[8] = {2000, 10000, 50000}, nn = 8, reps = 5;
  PetscBool flg;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsGetIntArray(nullptr, nullptr, "-n", ns, &nn, &flg));
  if (!flg) nn = 3;
  PetscCall(PetscOptionsGetInt(nullptr, nullptr, "-reps", &reps, nullptr));
  PetscBool shuffle = PETSC_FALSE;
  PetscCall(PetscOptionsGetBool(nullptr, nullptr, "-shuffle", &shuffle, nullptr));
  PetscCall(CheckOptionsUsed());
  PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                        "bench-step: jittered dense lattice packings (%s numbering), best of %" PetscInt_FMT " repetitions per stage\n"
                        "%8s %9s %12s %12s %12s %12s %10s %10s\n",
                        shuffle ? "random" : "lattice", reps, "N", "contacts", "detect(ms)", "assemble(ms)", "MatMult(ms)", "det+asm/c(ns)",
                        "ratio", "blocks/row"));
  double first_per_contact = 0;
  for (PetscInt t = 0; t < nn; t++) {
    World w = MakePacking(ns[t], 1 + (unsigned)t, shuffle);
    Assembly a;
    DetectWork dw; // kept across repetitions, as the Stepper keeps it across steps
    double td = MinSeconds(reps, [&] { (void)DetectContacts(&w, &dw); });
    double ta = MinSeconds(reps, [&] { (void)AssembleProblem(w, w.s.v, w.s.w, 0.0, &a); });
    Vec x, y;
    PetscCall(MatCreateVecs(a.fc.W, &x, &y));
    PetscCall(VecSet(x, 1.0));
    // MatMult is much shorter: time a batch of 20 per repetition.
    double tm = MinSeconds(reps, [&] {
                  for (int k = 0; k < 20; k++) (void)MatMult(a.fc.W, x, y);
                }) / 20;
    MatInfo info;
    PetscCall(MatGetInfo(a.fc.W, MAT_LOCAL, &info));
    const PetscInt nc = w.c.size();
    const double per_contact = (td + ta) / nc * 1e9;
    if (t == 0) first_per_contact = per_contact;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%8" PetscInt_FMT " %9" PetscInt_FMT " %12.3f %12.3f %12.4f %12.1f %10.2f %10.2f\n",
                          w.s.size(), nc, td * 1e3, ta * 1e3, tm * 1e3, per_contact, (td + ta) / tm,
                          info.nz_used / 9.0 / std::max<PetscInt>(1, nc)));
    if (t == nn - 1 && nn > 1)
      PetscCall(PetscPrintf(PETSC_COMM_WORLD,
                            "growth of (detect + assemble) per contact from N = %" PetscInt_FMT " to %" PetscInt_FMT
                            ": %.2fx (target <= 1.5x)\n",
                            ns[0], ns[nn - 1], per_contact / first_per_contact));
    PetscCall(VecDestroy(&x));
    PetscCall(VecDestroy(&y));
    PetscCall(FCProblemDestroy(&a.fc));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

int main(int argc, char **argv) { return RunProgram(argc, argv, "bench_step [-n 2000,10000,50000] [-reps 5] [-shuffle]\n", Bench); }
