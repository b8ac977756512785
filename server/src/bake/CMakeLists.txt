# bake: vicinity shading, per-particle ambient-occlusion textures: the rays of one texel
# (TexelSampler), one particle's texture (ParticleBaker: inside texels, probe, dilation, the live
# estimate), the parallel schedule of particles (BakeScheduler) and the file bake that streams
# rows to a sink in particle order (Baker, BakeToFile).
add_library(vicinity_bake STATIC BakeSettings.cpp BakeScheduler.cpp Baker.cpp BakeToFile.cpp Dilation.cpp NeighbourCulling.cpp
            ParticleBaker.cpp TexelRays.cpp TexelSampler.cpp)
target_link_libraries(vicinity_bake PUBLIC vicinity_trace vicinity_textures TBB::tbb)
# The ray loops are compiled twice (target_clones, base/CpuDispatch.h: AVX2 and baseline x86-64,
# chosen at load time; once, baseline, under TSan). Without contraction into FMA both clones round
# identically, so a bake is the same bit for bit on every x86-64 machine.
# Nothing reads floating-point exception flags; without -fno-trapping-math GCC keeps the
# comparisons of the neighbour selection from vectorising (values and rounding do not change).
target_compile_options(vicinity_bake PRIVATE -ffp-contract=off -fno-trapping-math)

if(VICINITY_TESTS)
  vicinity_add_test(bake_tests SOURCES Sampling_test.cpp Dilation_test.cpp Baker_test.cpp BakedLight_test.cpp ParticleBaker_test.cpp
                    StopSignal_test.cpp TextureStorage_test.cpp
                    LIBS vicinity_bake)
endif()
