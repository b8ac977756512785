// VICINITY_X86_64_V3_CLONES: compile a hot loop twice, for AVX2 (x86-64-v3) and for baseline
// x86-64, and pick one at load time (GCC's target_clones: an ifunc whose resolver the dynamic
// loader runs during relocation).
//
// Under ThreadSanitizer (`make test-tsan`) the attribute is dropped and the loop is compiled
// once, for baseline x86-64: GCC instruments the ifunc resolver like any other function, and the
// loader runs it before the TSan runtime is initialised, so every binary that links the bake
// crashed at start. A build without TSan is unchanged; the clones round identically anyway
// (-ffp-contract=off, server/src/bake/CMakeLists.txt), so TSan tests the same arithmetic.
#pragma once

#if defined(__SANITIZE_THREAD__)
#define VICINITY_X86_64_V3_CLONES
#else
#define VICINITY_X86_64_V3_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
