#!/usr/bin/env bash
# What a Slurm task costs over a local worker: a catalogue of N tiny jobs (a 6 x 5 sheet,
# 0.25 s simulated, one 64x48 picture: about 0.3 s of work each) run with --force by the
# local pool (-j CPUS) and through --executor slurm --wait on the test cluster
# (tests/slurm/cluster.sh), alternating, ROUNDS times. Prints each run's wall time and
# the overhead per task: (slurm - local) x CPUS / N.
#   usage: tests/bench/slurm_overhead.sh DRAPE_BINARY [N=8] [ROUNDS=3]
set -euo pipefail
drape=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
n=${2:-8}
rounds=${3:-3}
here=$(cd "$(dirname "$0")/.." && pwd)
base=$(mktemp -d -t slurm.XXXX)
work=$(mktemp -d -t drape_slurm_bench.XXXX)
trap 'bash "$here/slurm/cluster.sh" down "$base"; rm -rf "$base" "$work"' EXIT
export SLURM_CONF=$(bash "$here/slurm/cluster.sh" up "$base")
cpus=$(sinfo -h -N -o %c)
cd "$work"
mkdir sheet
cp "$here/slurm/sheet.toml" sheet/scene.toml
{
  echo 'width_px = 64'
  echo 'height_px = 48'
  printf '[[garments]]\nname = "sheet"\nscene = "sheet/scene.toml"\n'
  for i in $(seq "$n"); do
    printf '[fabric]\ndensity_kg_m2 = 0.%d\ntensile_N_per_m = 800.0\nshear_N_per_m = 50.0\nbending_N_m = 5.0e-6\n' "$i" > "f$i.toml"
    printf '[[fabrics]]\nname = "f%d"\nfile = "f%d.toml"\n' "$i" "$i"
  done
  printf '[[views]]\nname = "front"\ncamera = "front"\n'
} > catalogue.toml
now() { date +%s.%N; }
for r in $(seq "$rounds"); do
  t0=$(now); "$drape" catalogue catalogue.toml -o out -j "$cpus" --force -q; t1=$(now)
  "$drape" catalogue catalogue.toml -o out --executor slurm --force --wait -q > /dev/null; t2=$(now)
  awk -v a="$t0" -v b="$t1" -v c="$t2" -v n="$n" -v k="$cpus" -v r="$r" 'BEGIN {
    printf "round %d: local pool %.2f s, slurm %.2f s, %d tasks on %d CPUs: %.2f s more a task\n",
           r, b - a, c - b, n, k, ((c - b) - (b - a)) * k / n }'
done
