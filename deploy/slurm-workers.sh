#!/usr/bin/env bash
# Slurm job array: one lbsweep worker per node, all connecting to one coordinator.
#
# On the coordinator host (reachable from the compute nodes; open TCP port 7447):
#     lbsweep serve sweeps/fig4-ours.toml --listen tcp/0.0.0.0:7447 --zenoh-config router.json5
# Then submit this script, saying where the coordinator is:
#     sbatch --array=0-15 --export=ALL,COORDINATOR=tcp/login1.cluster:7447 deploy/slurm-workers.sh
#
# Each array task takes a whole node and runs one worker with a thread per core. Workers
# pull tasks, so nodes may start late, be preempted or die: a vanished worker's tasks go
# back to the others, and a worker exits 0 when the sweep is done (the array ends with it).
# Nothing needs to be copied back: results travel to the coordinator, which writes the tables.

#SBATCH --job-name=lbsweep-workers
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --exclusive
#SBATCH --time=04:00:00
#SBATCH --output=lbsweep-worker-%A_%a.log

set -euo pipefail

: "${COORDINATOR:?set COORDINATOR=tcp/HOST:PORT, the --listen address of the coordinator with its host name}"
# The worker binary: built once with `cargo build --release -p lbsweep-worker` on a shared
# file system, or copied to each node.
WORKER="${LBSWEEP_WORKER:-$HOME/lbsweep/target/release/lbsweep-worker}"
# A Zenoh config with the worker's credentials and/or the CA certificate for TLS
# (README: "Running on several machines"); leave unset on a trusted network.
CONFIG_ARGS=()
if [[ -n "${LBSWEEP_ZENOH_CONFIG:-}" ]]; then
    CONFIG_ARGS=(--zenoh-config "$LBSWEEP_ZENOH_CONFIG")
fi

# One thread per core Slurm gave us; wait up to 30 min for the coordinator to come up.
exec "$WORKER" --connect "$COORDINATOR" --threads "${SLURM_CPUS_ON_NODE:-$(nproc)}" \
    --wait-secs 1800 "${CONFIG_ARGS[@]}"
