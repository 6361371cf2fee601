#!/usr/bin/env bash
# Multi-host run across two Linux network namespaces joined by a veth pair,
# with unicast discovery only (initial peers), no multicast:
#   host a (10.231.N.1): plant, sensor
#   host b (10.231.N.2): reference, observer, controller, fault_injector, recorder
# The recording must be byte-identical to the one-process run, no multicast
# frame may cross the link, and namespaces and processes are removed
# afterwards, also when the test fails.
# Usage: multihost_netns_test.sh SBW_BINARY SOURCE_DIR [DURATION_S] [DOMAIN_ID]
set -euo pipefail
sbw=$1
src=$2
duration=${3:-30}
domain=${4:-26}

if [[ $(id -u) -ne 0 ]] || ! command -v ip > /dev/null; then
  echo "SKIP: needs root and iproute2 to create network namespaces"
  exit 77
fi

tag="sbw$$"
ns_a="${tag}a"
ns_b="${tag}b"
subnet="10.231.$(( $$ % 250 ))"
dir=$(mktemp -d /tmp/sbw_netns.XXXXXX)
pids=()

cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill -TERM "$p" 2> /dev/null || true; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -KILL "$p" 2> /dev/null || true; done
  ip netns pids "$ns_a" 2> /dev/null | xargs -r kill -KILL 2> /dev/null || true
  ip netns pids "$ns_b" 2> /dev/null | xargs -r kill -KILL 2> /dev/null || true
  ip netns del "$ns_a" 2> /dev/null || true
  ip netns del "$ns_b" 2> /dev/null || true
  if [[ $rc -ne 0 ]]; then
    echo "--- logs (test failed, rc=$rc) ---"
    tail -n 20 "$dir"/*.log 2> /dev/null || true
  fi
  rm -rf "$dir"
  exit $rc
}
trap cleanup EXIT INT TERM

# Two hosts and a wire between them; IPv6 off so that nothing but DDS talks.
ip netns add "$ns_a"
ip netns add "$ns_b"
ip link add "${tag}x" type veth peer name "${tag}y"
ip link set "${tag}x" netns "$ns_a"
ip link set "${tag}y" netns "$ns_b"
for ns in "$ns_a" "$ns_b"; do
  ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1
  ip -n "$ns" link set lo up
done
ip -n "$ns_a" addr add "$subnet.1/24" dev "${tag}x"
ip -n "$ns_b" addr add "$subnet.2/24" dev "${tag}y"
ip -n "$ns_a" link set "${tag}x" up
ip -n "$ns_b" link set "${tag}y" up

# The deployment: paper-distributed.yaml with two hosts (b first: the default
# host of the components that name none) and the rig (plant, sensor) on a.
sets=(--set "hosts={b: {address: $subnet.2}, a: {address: $subnet.1}}"
      --set components.plant.host=a --set components.sensor.host=a)
deployment="$src/deployment/paper-distributed.yaml"
"$sbw" validate "$deployment" "${sets[@]}" > /dev/null

ip netns exec "$ns_a" "$sbw" launch "$deployment" "${sets[@]}" --host a --out "$dir/a" --domain-id "$domain" \
  --duration "$duration" --quiet > "$dir/a.log" 2>&1 &
pids+=($!)
ip netns exec "$ns_b" "$sbw" launch "$deployment" "${sets[@]}" --host b --out "$dir/b" --domain-id "$domain" \
  --duration "$duration" --quiet > "$dir/b.log" 2>&1 &
pids+=($!)
rc_a=0
rc_b=0
wait "${pids[0]}" || rc_a=$?
wait "${pids[1]}" || rc_b=$?
pids=()
echo "host a exit $rc_a, host b exit $rc_b"
[[ $rc_a -eq 0 && $rc_b -eq 0 ]] || { echo "FAIL: a launcher failed"; exit 1; }

# The same run in one process.
"$sbw" run "$deployment" --set transport=local --out "$dir/local" --duration "$duration" --quiet > /dev/null
if ! cmp "$dir/local/recording.csv" "$dir/b/recording.csv"; then
  echo "FAIL: the two-host recording differs from the one-process run"
  exit 1
fi
rows=$(($(wc -l < "$dir/b/recording.csv") - 1))
echo "two-host recording byte-identical to one process ($rows rows)"

# Unicast only: no multicast frame was received on either end of the wire.
for pair in "$ns_a:${tag}x" "$ns_b:${tag}y"; do
  ns=${pair%%:*}
  dev=${pair##*:}
  mcast=$(ip -n "$ns" -s -j link show "$dev" | python3 -c 'import json,sys; print(json.load(sys.stdin)[0]["stats64"]["rx"]["multicast"])')
  echo "$dev multicast frames received: $mcast"
  [[ $mcast -eq 0 ]] || { echo "FAIL: multicast seen on $dev"; exit 1; }
done
echo "PASS"
