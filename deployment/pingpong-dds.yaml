# Two relays in two processes: ping reads pong of the previous step, pong
# reads ping of this step, so every lockstep step is one DDS round trip
# (2 hops). The baseline of tests/bench/bench_distributed.cc.
name: pingpong
period: 0.001
duration: 10.0
mode: lockstep
transport: dds
dds: {domain_id: 43}
components:
  ping:
    type: relay
    remap: {in: pong, out: ping}
    params: {delayed: true}
  pong:
    type: relay
    remap: {in: ping, out: pong}
