#pragma once
// Hot kernels compiled for several x86-64 instruction-set levels in one binary: the baseline
// (SSE2), v3 (AVX2, FMA) and v4 (AVX-512), the best the CPU has chosen at load time by GCC's
// function multiversioning (an ifunc per kernel). What a kernel inlines is compiled at its level;
// what it calls stays at the baseline. A build for the build machine's own CPU (STAIRCASE_NATIVE)
// has one version, as have other compilers and targets.
//
// The library is compiled with -ffp-contract=off, so no level fuses a multiply and an add that
// another does not: every level computes every force, position and velocity to the same bits, and
// a trajectory is the same on every CPU. Sums that a kernel reduces in SIMD lanes (the dissipated
// energies of a block of pairs) are added in an order that depends on the vector width: they agree
// to rounding, not to the bit.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(STAIRCASE_NATIVE_BUILD)
#define STAIRCASE_MULTIVERSION __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define STAIRCASE_MULTIVERSION
#endif

namespace staircase::core {

// The level the multiversioned kernels run at on this CPU: "x86-64-v4 (AVX-512)", "x86-64-v3
// (AVX2, FMA)", "x86-64 (SSE2)", or "native (-march=native build)" / "single version" where the
// kernels have one version.
const char* kernel_level();

}  // namespace staircase::core
