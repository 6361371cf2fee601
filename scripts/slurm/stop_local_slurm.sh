#!/usr/bin/env bash
# Stops the single-node Slurm of start_local_slurm.sh (its state directory).
state=${1:?usage: stop_local_slurm.sh STATE_DIR}
pids=()
for pid_file in "$state/slurmd.pid" "$state/slurmctld.pid"; do
  [[ -s $pid_file ]] && pids+=("$(cat "$pid_file")")
done
((${#pids[@]})) || exit 0
kill "${pids[@]}" 2> /dev/null || true
# Gone before the state directory is removed (up to 10 s, then SIGKILL).
for _ in $(seq 1 50); do
  alive=0
  for p in "${pids[@]}"; do kill -0 "$p" 2> /dev/null && alive=1; done
  ((alive)) || exit 0
  sleep 0.2
done
kill -9 "${pids[@]}" 2> /dev/null || true
exit 0
