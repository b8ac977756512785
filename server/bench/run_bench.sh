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

echo "## render: 1280x720 frames, 1 and 2 threads, with the raw Embree rate for the same rays (best of 3)"
"$bin/bench_render" --repeat 3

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
echo "## live AO across crop changes: texels changed by a cut, by distance from it (unbounded rays, and bounded to 4 radii)"
"$bin/bench_reuse" --n 20000 --samples 16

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

# The issue's full-size bake (955k fireball, every sample, then with the hidden-particle probe)
# takes about 21 minutes on 2 cores: only with VICINITY_BENCH_FULL=1.
if [ "${VICINITY_BENCH_FULL:-0}" = 1 ]; then
  echo "## bake: the 955k fireball, 16x16, S=49, full and with leave-outs"
  "$bin/bench_bake" --fireball-full 955464
  echo "## live AO on the 955k fireball: half-space cut, 1280x720 (the issue's targets)"
  /usr/bin/python3 "$(dirname "$0")/bench_live_ao.py" "$bin/vicinity" "$data" --scene fireball:955464
fi
