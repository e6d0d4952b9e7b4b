#!/usr/bin/env bash
# The Slurm executor on a real single-node cluster (tests/slurm/cluster.sh): a small
# catalogue of three jobs, one failing on purpose (a step 54 times its stable bound),
# through `drape catalogue --executor slurm --wait`, against a local-pool run of the same
# manifest: the same images byte for byte, the same stamps and statuses, the failure with
# its error and its Slurm log linked from index.html; done tasks not submitted again;
# --status; --cancel of held (pending) tasks; threads from SLURM_CPUS_PER_TASK. Every
# daemon is stopped by its PID on exit, whatever happens. When Slurm cannot start here the
# test fails, saying why (it does not skip).
#   usage: tests/slurm/catalogue_on_slurm.sh DRAPE_BINARY
set -euo pipefail
drape=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
here=$(cd "$(dirname "$0")" && pwd)
base=$(mktemp -d -t slurm.XXXX)   # short: munge's socket path
work=$(mktemp -d -t drape_slurm_test.XXXX)
trap 'bash "$here/cluster.sh" down "$base"; rm -rf "$base" "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
check() { grep -q -- "$1" "$2" || { echo "--- $2" >&2; cat "$2" >&2; fail "'$1' not in $2"; }; }

if ! conf=$(bash "$here/cluster.sh" up "$base"); then
  fail "Slurm could not start on this machine (cluster.sh up, above); install slurm-wlm and munge (pipeline/setup.sh)"
fi
export SLURM_CONF=$conf
echo "cluster up: $(sinfo -h -N -o '%N %t %c CPUs')"

# the catalogue: a hanging sheet and the same over a sphere (0.25 s each), and a sheet
# that diverges at its second step
cd "$work"
scene() {  # a folder with the sheet at step $2, $3 appended
  mkdir -p "$1"
  { sed "s/^step_s = .*/step_s = $2/" "$here/sheet.toml"; printf '%s\n' "$3"; } > "$1/scene.toml"
}
scene sheet 2.0e-4 ""
scene ball 2.0e-4 $'[[colliders]]\ntype = "sphere"\ncenter_m = [0.0, 0.55, 0.0]\nradius_m = 0.15'
scene stiff 0.04 ""
printf '[fabric]\ndensity_kg_m2 = 0.1\ntensile_N_per_m = 800.0\nshear_N_per_m = 50.0\nbending_N_m = 5.0e-6\n' > light.toml
cat > catalogue.toml <<'MANIFEST'
width_px = 64
height_px = 48
[[garments]]
name = "sheet"
scene = "sheet/scene.toml"
[[garments]]
name = "ball"
scene = "ball/scene.toml"
[[garments]]
name = "stiff"
scene = "stiff/scene.toml"
[[fabrics]]
name = "light"
file = "light.toml"
[[views]]
name = "front"
camera = "front"
[[views]]
name = "side"
camera = "side"
width_px = 32
height_px = 32
MANIFEST

# on Slurm, waiting: one task fails, so exit status 1
set +e
"$drape" catalogue catalogue.toml -o on_slurm --executor slurm --wait > slurm.out 2> slurm.err
status=$?
set -e
cat slurm.out slurm.err
[ "$status" = 1 ] || fail "--executor slurm --wait exited $status, expected 1 (one job fails)"
check '^array [0-9]* 3 tasks$' slurm.out
check '^index [0-9]*$' slurm.out
check '2 jobs done on Slurm, 0 already done, 1 failed' slurm.err
check 'job stiff__light__base failed: the simulation of' slurm.err
# the local pool on the same manifest
set +e
"$drape" catalogue catalogue.toml -o local -j 2 > local.out 2> local.err
status=$?
set -e
[ "$status" = 1 ] || { cat local.err; fail "the local pool exited $status, expected 1"; }

# the same pictures, byte for byte, and the same stamps and failures
for job in sheet__light__base ball__light__base; do
  for view in front side; do
    for kind in images thumbs; do
      f=$kind/${job}__$view.png
      [ -s "on_slurm/$f" ] || fail "on_slurm/$f is missing"
      cmp "on_slurm/$f" "local/$f" || fail "on_slurm/$f and local/$f differ"
    done
  done
  [ -s "on_slurm/jobs/$job/done.json" ] || fail "no stamp for $job on Slurm"
done
[ ! -e on_slurm/jobs/stiff__light__base/done.json ] || fail "the failed job has a stamp"
[ ! -e on_slurm/images/stiff__light__base__front.png ] || fail "the failed job has a picture"
for out in on_slurm local; do
  check 'exit status 3' "$out/jobs/stiff__light__base/error.txt"
  [ "$(grep -c '"status": "done"' "$out/index.json")" = 2 ] || fail "$out/index.json: expected 2 jobs done"
  [ "$(grep -c '"status": "failed"' "$out/index.json")" = 1 ] || fail "$out/index.json: expected 1 job failed"
  [ "$(grep -c '<img' "$out/index.html")" = 4 ] || fail "$out/index.html: expected 4 pictures"
  check 'Failed jobs' "$out/index.html"
done
# the same index but for the Slurm logs' links (and the output folder's name in the error)
diff <(grep -v '"slurm_log"' local/index.json) <(grep -v '"slurm_log"' on_slurm/index.json | sed 's#on_slurm/#local/#') ||
  fail "on_slurm/index.json and local/index.json differ (but for slurm_log)"
# the failure's links: its error and the Slurm log, which holds drape's own message
log=$(grep -o 'href="slurm/logs/[0-9_]*\.out"' on_slurm/index.html | head -n 1 | sed 's/href="//; s/"$//')
[ -n "$log" ] || fail "on_slurm/index.html links no Slurm log"
check 'href="jobs/stiff__light__base/error.txt"' on_slurm/index.html
check 'simulation diverged at step' "on_slurm/$log"
check 'on 1 threads (SLURM_CPUS_PER_TASK)' "on_slurm/$log"
check '"slurm_log": "slurm/logs/' on_slurm/index.json

# --status: per job
"$drape" catalogue catalogue.toml -o on_slurm --status > status.out
cat status.out
check '^sheet__light__base  *done$' status.out
check '^stiff__light__base  *failed: the simulation of' status.out
check '3 jobs: 2 done, 1 failed, 0 queued, 0 missing' status.out

# again: the done jobs are not submitted, the failed one is (and fails again)
set +e
"$drape" catalogue catalogue.toml -o on_slurm --executor slurm --wait > again.out 2> again.err
status=$?
set -e
[ "$status" = 1 ] || { cat again.err; fail "the second submission exited $status, expected 1"; }
check '^array [0-9]* 1 tasks$' again.out
check '1 jobs submitted to Slurm (2 already done)' again.err

# held tasks are pending: --status shows them queued, a second submission is refused,
# --cancel removes them (and, none running, the held index job) and writes the index
"$drape" catalogue catalogue.toml -o on_slurm --executor slurm --force --sbatch-arg=--hold -q > held.out
check '^array [0-9]* 3 tasks$' held.out
"$drape" catalogue catalogue.toml -o on_slurm --status > held_status.out
check '3 jobs: 0 done, 0 failed, 3 queued, 0 missing' held_status.out
check '^sheet__light__base  *pending (Slurm)' held_status.out
set +e
"$drape" catalogue catalogue.toml -o on_slurm --executor slurm > refused.out 2> refused.err
status=$?
set -e
[ "$status" = 1 ] || fail "a submission beside a queued one exited $status, expected 1"
check 'are still queued; see --status' refused.err
"$drape" catalogue catalogue.toml -o on_slurm --cancel 2> cancel.err
check 'cancelled; none running: the index job [0-9]* cancelled' cancel.err
for _ in $(seq 300); do [ -z "$(squeue -h -o %i)" ] && break; sleep 0.2; done
[ -z "$(squeue -h -o %i)" ] || fail "the queue did not drain after --cancel: $(squeue -h)"
"$drape" catalogue catalogue.toml -o on_slurm --status > cancelled.out
check '3 jobs: 0 done, 0 failed, 0 queued, 3 missing' cancelled.out
[ "$(grep -c '"status": "missing"' on_slurm/index.json)" = 3 ] || fail "the index after the cancel does not say 3 missing"
echo "PASS"
