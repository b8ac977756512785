#!/usr/bin/env bash
# make bench: the figures docs/BENCHMARKS.md records. Usage: run_bench.sh BUILD_DIR DATA_DIR
# Generates its inputs with `vicinity gen` (deterministic seeds), then runs each benchmark in a
# fresh process so peak-memory figures belong to one load.
set -euo pipefail
build=$1
data=$2
bin=$build/bin
mkdir -p "$data"

echo "# make bench on $(hostname), $(nproc) cores, $(date -u +%Y-%m-%dT%H:%MZ)"
echo "# cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"

echo "## load: 1M particles (vicinity gen random -n 1000000 --seed 1), page cache warm, best of 3"
for f in random-1m.ply random-1m.csv; do
  [ -f "$data/$f" ] || "$bin/vicinity" gen random -n 1000000 --seed 1 -o "$data/$f" >/dev/null
  cat "$data/$f" >/dev/null  # warm the page cache: this measures parsing, not the disk
  "$bin/bench_load" "$data/$f" --repeat 3
done
echo "## load: 1M particles with 4 varying attributes and per-particle radii (MPM-like columns)"
if [ ! -f "$data/mpm-1m.ply" ]; then
  "$bin/vicinity" gen fireball -n 1000000 --seed 1 -o "$data/fireball-1m.csv" >/dev/null
  # Vary the radius and add two more columns, so every column is stored (the worst case for memory).
  awk -F, 'NR == 1 {print $0 ",J,material"; next}
           {srand(NR); $4 = $4 * (0.5 + rand()); print $1 "," $2 "," $3 "," $4 "," $5 "," $6 "," rand() "," (NR % 3)}' \
    OFS=, "$data/fireball-1m.csv" > "$data/mpm-1m.csv.tmp" && mv "$data/mpm-1m.csv.tmp" "$data/mpm-1m.csv"
  "$bin/vicinity" info "$data/mpm-1m.csv" >/dev/null
fi
for f in mpm-1m.csv; do
  cat "$data/$f" >/dev/null
  "$bin/bench_load" "$data/$f" --repeat 3
done

echo "## load: molecular-dynamics text formats, 1M atoms (positions of gen random -n 1000000 --seed 1, written by awk); CSV of the same scene as the baseline"
if [ ! -f "$data/water-1m.data" ] || [ ! -f "$data/water-1m.gro" ]; then
  n=$(($(wc -l < "$data/random-1m.csv") - 1))
  # LAMMPS data, full style (write_data's layout): water-like O H H molecules in a 100 A box, image flags.
  awk -F, -v n="$n" 'NR == 1 {printf "LAMMPS data file via write_data, version bench, timestep = 0, units = real\n\n%d atoms\n2 atom types\n\n0 100 xlo xhi\n0 100 ylo yhi\n0 100 zlo zhi\n\nMasses\n\n1 15.9994\n2 1.008\n\nAtoms # full\n\n", n; next}
       {t = (NR % 3 == 2) ? 1 : 2; printf "%d %d %d %.4f %.6f %.6f %.6f 0 0 0\n", NR - 1, int((NR - 2) / 3) + 1, t, (t == 1) ? -0.8476 : 0.4238, $1 * 100, $2 * 100, $3 * 100}
       END {printf "\nVelocities\n\n1 0 0 0\n"}' "$data/random-1m.csv" > "$data/water-1m.data.tmp" && mv "$data/water-1m.data.tmp" "$data/water-1m.data"
  # GROMACS .gro with velocities (%8.3f / %8.4f columns, numbers wrapped at 100,000 as GROMACS does) in a 10 nm box.
  awk -F, -v n="$n" 'NR == 1 {printf "bench water t= 0.00000 step= 0\n%5d\n", n; next}
       {i = NR - 1; name = (NR % 3 == 2) ? "OW" : "HW1"; printf "%5d%-5s%5s%5d%8.3f%8.3f%8.3f%8.4f%8.4f%8.4f\n", (int((i - 1) / 3) + 1) % 100000, "SOL", name, i % 100000, $1 * 10, $2 * 10, $3 * 10, 0.1, -0.2, 0.3}
       END {printf "  10.00000  10.00000  10.00000\n"}' "$data/random-1m.csv" > "$data/water-1m.gro.tmp" && mv "$data/water-1m.gro.tmp" "$data/water-1m.gro"
fi
for f in random-1m.csv water-1m.data water-1m.gro; do
  cat "$data/$f" >/dev/null
  "$bin/bench_load" "$data/$f" --repeat 3
done

echo "## series: a 200-step LAMMPS dump (gen fireball -n 100000 --steps 200, ~1.3 GB): first open (index build) and an open with its index against plain reads of the file, seeking to the last step against loading the first (best of 3, page cache warm)"
[ -f "$data/series-200.lammpstrj" ] || "$bin/vicinity" gen fireball -n 100000 --seed 1 --steps 200 -o "$data/series-200.lammpstrj" >/dev/null
cat "$data/series-200.lammpstrj" >/dev/null
"$bin/bench_series" "$data/series-200.lammpstrj" --repeat 3
echo "## series: the issue's 224k-particle, 50-step series (gen cylinder -n 224000 --steps 50, ~0.83 GB)"
[ -f "$data/series-224k-50.lammpstrj" ] || "$bin/vicinity" gen cylinder -n 224000 --seed 1 --steps 50 -o "$data/series-224k-50.lammpstrj" >/dev/null
cat "$data/series-224k-50.lammpstrj" >/dev/null
"$bin/bench_series" "$data/series-224k-50.lammpstrj" --repeat 3

echo "## series: live AO a step change keeps (step_reuse): the MPM-like swirl, real MD water (shared data, when present) and a series where one region moves"
[ -f "$data/swirl-20k-6.lammpstrj" ] || "$bin/vicinity" gen cylinder -n 20000 --seed 1 --steps 6 -o "$data/swirl-20k-6.lammpstrj" >/dev/null
"$bin/bench_step_reuse" "$data/swirl-20k-6.lammpstrj"
water="$(dirname "$0")/../../../shared/data/spce_all_coords.lammpstrj"
[ -f "$water" ] && "$bin/bench_step_reuse" "$water"
if [ ! -f "$data/region-20k-4.lammpstrj" ]; then
  # A fireball whose particles within 0.25 of the centre move by 0.01 along x per step, the rest
  # still (its bounds stay): an MD run where one region moves.
  "$bin/vicinity" gen fireball -n 20000 --seed 1 --steps 1 -o "$data/fireball-20k-1.lammpstrj" >/dev/null
  awk '{lines[NR] = $0} END {for (b = 0; b < 4; b++) for (i = 1; i <= NR; i++) { l = lines[i]; if (i == 2) { print b * 100; continue }
       if (i > 9) { split(l, f, " "); if (f[2] * f[2] + f[3] * f[3] + f[4] * f[4] < 0.0625) { f[2] += 0.01 * b; l = f[1]; for (j = 2; j <= length(f); j++) l = l " " f[j] } }
       print l }}' "$data/fireball-20k-1.lammpstrj" > "$data/region-20k-4.lammpstrj.tmp" && mv "$data/region-20k-4.lammpstrj.tmp" "$data/region-20k-4.lammpstrj"
fi
"$bin/bench_step_reuse" "$data/region-20k-4.lammpstrj"

echo "## series in the viewer: stepping and playing the 224k, 50-step series over loopback at 1280x720, prefetch on and off"
/usr/bin/python3 "$(dirname "$0")/bench_serve_series.py" "$bin/vicinity" "$data"

echo "## render: 1280x720 frames, 1 and 2 threads, with the raw Embree rate for the same rays (best of 3)"
"$bin/bench_render" --repeat 3

echo "## render: a resting view shaded again (a live-AO refresh), shadows traced or kept (200k fireball, median of 15)"
"$bin/bench_render" --reshade 200000 --repeat 15

echo "## codec: 1280x720 frames of the demo and 1M random scenes on the wire (one thread, best of 7)"
"$bin/bench_codec" --repeat 7

echo "## bake: error against run time for samples per texel (two-sphere analytic; dense lattice vs S=400)"
"$bin/bench_bake" --dense 2000 | tee "$data/bench_bake.md"
# The plot in docs/BENCHMARKS.md: Debian's python3 (with python3-matplotlib from deps/).
/usr/bin/python3 "$(dirname "$0")/plot_bake.py" "$data/bench_bake.md" "$data/bake-error-vs-time.png"
echo "plot: $data/bake-error-vs-time.png (copy to docs/ to update the one docs/BENCHMARKS.md shows)"

echo "## bake and render with baked direct light (20k fireball): its cost, and the shadow rays it saves"
"$bin/bench_bake" --light 20000
"$bin/bench_render" --baked-light 20000 --repeat 3

echo "## serve: loopback motion-to-photon latency and delivered fps at 1280x720 (demo fireball 200k, random 1M)"
/usr/bin/python3 "$(dirname "$0")/bench_serve.py" "$bin/vicinity" "$data"

echo "## serve while baking: interactive frame times idle and during a REST bake job (demo fireball 200k)"
/usr/bin/python3 "$(dirname "$0")/bench_serve_bake.py" "$bin/vicinity" "$data"

echo "## live AO (docs/LIVE_AO.md): a crop's vicinity shading baked while it is viewed, against a full re-bake in the same run"
/usr/bin/python3 "$(dirname "$0")/bench_live_ao.py" "$bin/vicinity" "$data" --scene fireball:200000 --scene cylinder:100000 \
  --scene random:30000 --plot "$data/live-ao-error-vs-time.png"
echo "plot: $data/live-ao-error-vs-time.png (copy to docs/ to update the one docs/LIVE_AO.md shows)"
echo "## live AO engine: where a live bake's time goes, against bake_to_file in the same process (no server)"
echo "## live AO: its work against vicinity bake's, both running side by side (CPU seconds; the VM's drift affects both alike)"
/usr/bin/python3 "$(dirname "$0")/bench_live_ao.py" "$bin/vicinity" "$data" --scene fireball:100000 --scene fireball:200000 --side-by-side 3
"$bin/bench_live_engine" --n 200000 --dir "$data"
echo "## live AO across crop changes: texels changed by a cut, by distance from it (unbounded rays, and bounded to 4 radii)"
"$bin/bench_reuse" --n 20000 --samples 16
echo "## live AO across crop changes: stand-ins beyond R radii (serve --live-ao-reuse-beyond), error against time"
"$bin/bench_stand_ins" --n 20000 --samples 16 --moved 0.05 --dir "$data"
"$bin/bench_stand_ins" --n 200000 --samples 16 --moved 0.05 --kinds fireball,random --beyond 16 --dir "$data"

echo "## degenerate inputs (issue 15): repeated, coincident and overlapping particles against the normal 20k fireball"
/usr/bin/python3 "$(dirname "$0")/bench_degenerate.py" "$bin/vicinity" "$data" --limit 120

echo "## memory per particle (docs/SCALING.md): peak RSS of info, render, bake, serve on the 1M fireball vs 1k"
/usr/bin/python3 "$(dirname "$0")/bench_memory.py" "$bin/vicinity" "$data"

echo "## bake over MPI ranks (docs/BAKING.md): 20k fireball, S=49, --threads 1 per rank; wall time and particles per rank"
if command -v mpirun >/dev/null; then
  [ -f "$data/fireball-20k.ply" ] || "$bin/vicinity" gen fireball -n 20000 -o "$data/fireball-20k.ply" >/dev/null
  for threads in 1 2; do
    TIMEFORMAT="single process, $threads threads: %R s"
    time "$bin/vicinity" bake "$data/fireball-20k.ply" -o "$data/mpi-1p.exr" --threads "$threads" --quiet >/dev/null
  done
  for ranks in 1 2 3; do
    TIMEFORMAT="mpirun -np $ranks: %R s"
    time env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
      OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none \
      mpirun --oversubscribe --allow-run-as-root -np "$ranks" "$bin/vicinity" bake --mpi "$data/fireball-20k.ply" \
      -o "$data/mpi-${ranks}r.exr" --threads 1 --quiet | grep '^mpi:'
    cmp -s "$data/mpi-1p.exr" "$data/mpi-${ranks}r.exr" && echo "  identical to the single-process file"
  done
else
  echo "mpirun not found (openmpi-bin): skipped"
fi

echo "## texture files (issue 14): compressions, and load time and peak RSS of 20k, 200k and 1M fireball bakes (S=49, --hidden-probe 4)"
# Baked once (the 1M bake takes several minutes on 2 cores) and kept in DATA_DIR. Each load is a
# fresh process; the baselines of the same run are the same rows in the layout before issue 14
# (version 1, FLOAT ao and inside), loaded by the same binary, and the version 2 file decoded by
# OpenEXR's InputFile instead of the chunk reader (--decoder openexr).
for n in 20000 200000 1000000; do
  scene="$data/fireball-tex-$n.ply" tex="$data/fireball-tex-$n.exr"
  [ -f "$scene" ] || "$bin/vicinity" gen fireball -n "$n" -o "$scene" >/dev/null
  [ -f "$tex" ] || "$bin/vicinity" bake "$scene" -o "$tex" --hidden-probe 4 --quiet >/dev/null
  [ -f "$tex.v1.exr" ] || "$bin/bench_textures" write-v1 "$tex" "$tex.v1.exr"
  cat "$tex" "$tex.v1.exr" >/dev/null  # page cache warm: this measures decoding, not the disk
  for f in "$tex.v1.exr" "$tex"; do
    for tolerance in 1 -1; do "$bin/bench_textures" load "$f" "$scene" --tolerance "$tolerance"; done
  done
  for tolerance in 1 -1; do "$bin/bench_textures" load "$tex" "$scene" --tolerance "$tolerance" --decoder openexr; done
  # The cache of the 8-bit set (textures/TextureCache.h): the first load decodes and writes it,
  # the second reads it (a fresh copy of the file, so no cache from an earlier run applies).
  cp "$tex" "$tex.cached.exr"
  for tolerance in 1 -1; do
    for pass in write read; do "$bin/bench_textures" load "$tex.cached.exr" "$scene" --tolerance "$tolerance" --cache on; done
  done
  rm -f "$tex.cached.exr" "$data/.fireball-tex-$n.exr.cached.exr".t*.vicinity-texset
done
# Codebook storage's price at load (docs/BAKING.md): decoded, then its own cache written and read.
tex="$data/fireball-tex-1000000.exr" scene="$data/fireball-tex-1000000.ply"
"$bin/bench_textures" load "$tex" "$scene" --storage full
"$bin/bench_textures" load "$tex" "$scene" --storage codebook
cp "$tex" "$tex.cb.exr"
for pass in write read; do "$bin/bench_textures" load "$tex.cb.exr" "$scene" --storage codebook --cache on; done
rm -f "$tex.cb.exr" "$data/.fireball-tex-1000000.exr.cb.exr".t*.vicinity-texset
"$bin/bench_textures" compressions "$data/fireball-tex-1000000.exr"

echo "## texture levels (issue 14, item 2): bytes per visible particle against the lookup error, and the bake's own noise"
# The 20k fireball baked again with another seed: the Monte Carlo noise no compression is judged below.
tex20="$data/fireball-tex-20000.exr"
[ -f "$tex20.seed2.exr" ] || "$bin/vicinity" bake "$data/fireball-tex-20000.ply" -o "$tex20.seed2.exr" --hidden-probe 4 --seed 2 --quiet >/dev/null
# And with 16x the samples (S = 784, about 4.5 minutes on 2 cores): the converged AO the candidate
# encodings are judged against in the second table.
[ -f "$tex20.s784.exr" ] || "$bin/vicinity" bake "$data/fireball-tex-20000.ply" -o "$tex20.s784.exr" --hidden-probe 4 --samples 784 --seed 3 --quiet >/dev/null
"$bin/bench_texture_levels" "$tex20" "$data/fireball-tex-20000.ply" --versus "$tex20.seed2.exr" --converged "$tex20.s784.exr"
"$bin/bench_texture_levels" "$data/fireball-tex-1000000.exr" "$data/fireball-tex-1000000.ply"

echo "## compression in memory (issue 14, item 2): four scenes of 5,000 particles, the storages and candidate encodings against converged bakes (S = 784)"
# The fireball, the dense lattice, sparse random spheres and SPC/E water with van der Waals radii
# (shared data, when present): the MD-like scene of mixed, overlapping radii.
for kind in fireball cylinder random water; do
  scene="$data/levels-$kind-5000.ply"
  if [ "$kind" = water ]; then
    [ -f "$water" ] || continue
    [ -f "$scene" ] || /usr/bin/python3 "$(dirname "$0")/water_vdw_ply.py" "$water" "$scene"
  else
    [ -f "$scene" ] || "$bin/vicinity" gen "$kind" -n 5000 -o "$scene" >/dev/null
  fi
  for run in "seed1:--seed 1" "seed2:--seed 2" "s784:--seed 3 --samples 784"; do
    out="${scene%.ply}.${run%%:*}.exr"
    # shellcheck disable=SC2086  # the bake's own options, split on purpose
    [ -f "$out" ] || "$bin/vicinity" bake "$scene" -o "$out" --hidden-probe 4 ${run#*:} --texture-cache off --quiet >/dev/null
  done
  echo "### $kind"
  "$bin/bench_texture_levels" "${scene%.ply}.seed1.exr" "$scene" --versus "${scene%.ply}.seed2.exr" --converged "${scene%.ply}.s784.exr"
done

# The issue's full-size bake (955k fireball, every sample, then with the hidden-particle probe)
# takes about 21 minutes on 2 cores: only with VICINITY_BENCH_FULL=1.
if [ "${VICINITY_BENCH_FULL:-0}" = 1 ]; then
  echo "## bake: the 955k fireball, 16x16, S=49, full and with leave-outs"
  "$bin/bench_bake" --fireball-full 955464
  echo "## live AO on the 955k fireball: half-space cut, 1280x720 (the issue's targets), three live runs each against a full re-bake after it"
  /usr/bin/python3 "$(dirname "$0")/bench_live_ao.py" "$bin/vicinity" "$data" --scene fireball:955464 --orbit 0 --repeat 3
  /usr/bin/python3 "$(dirname "$0")/bench_live_ao.py" "$bin/vicinity" "$data" --scene fireball:955464 --side-by-side 2
fi
