# deployment/paper.yaml as a distributed run: every component in its own
# process, connected by Fast DDS, in lockstep. Only `transport`, `dds`,
# `hosts` and the DSC filter's `kappa` differ from paper.yaml: 0.1 s, the
# paper's own, where paper.yaml has 0.02 s. In real time a torque that
# reaches the plant late is applied a period late, and with 0.02 s one
# period of delay throws the loop out of its funnel (tests
# ActuationDelay.*, docs/benchmarks/distributed-experiments.md "Torques applied late"). The
# recording is byte-identical to this deployment run in one process
# (`--set transport=local`; tests/distributed_test.cc).
#   sbw launch deployment/paper-distributed.yaml --out runs/paper-distributed
# To place components on several machines, list the hosts and give each
# component a `host:` (see docs/benchmarks/distributed-experiments.md).
# In real time (`--set mode=realtime`) the six components of the loop run
# their steps on CPU 1 (`realtime.cpus`; ignored in lockstep): the chain is
# sequential anyway, and on one CPU it is held up by the stalls of one vCPU
# instead of two - measured, half the plant's misses (docs/benchmarks/distributed-experiments.md,
# "The chain on one CPU"). `--set components.NAME.realtime.cpus=[]` undoes it.
# A step of theirs that begins more than 20 ms late (the host stopped that
# CPU, and the whole loop with it) pauses the run: every release moves later
# by the whole periods it is behind, instead of the loop running them back to
# back on held torques, which it does not survive past 50 ms (docs/benchmarks/distributed-experiments.md,
# "A stall of the whole loop"). Counted per component (pauses, paused_ms);
# `pause_after_us=0` undoes it.
name: paper-distributed
description: Section 5 scenario, working variant, one process per component over DDS
seed: 1
period: 0.001        # base period [s]: controller and observer at 1 kHz
duration: 30.0       # simulated time [s]
mode: lockstep
transport: dds
dds:
  domain_id: 42
  shared_memory: true
  match_timeout: 15.0
  input_timeout: 5.0
  lease_duration: 0     # 0: the input timeout (a stall shorter than it completes)
  lookahead: 16
hosts:
  localhost: {address: 127.0.0.1}

components:
  # First, so that its chi_1 column comes first in the recording (the order of
  # execution follows the wiring, not this list).
  metrics:
    type: run_metrics     # chi_1 = y - y_d against the funnel; summary figures and verdict
    process: recorder
  reference:
    type: reference
    realtime: {cpus: [1], pause_after_us: 20000}   # mode realtime: the chain on one CPU; pause after a stall
    params:
      shape: sine
      amplitude: 0.4       # y_d = 0.4 sin(0.4 t)
      frequency: 0.4
      mu_0: 0.3            # mu(t) = (0.3 - 0.01) e^{-0.5 t} + 0.01
      mu_inf: 0.01
      mu_rate: 0.5

  plant:
    type: plant
    realtime: {cpus: [1], pause_after_us: 20000}   # mode realtime: the chain on one CPU; pause after a stall
    params:
      initial_state: [0.1, 0.0, 0.0, 0.0]   # x_1(0) = 0.1, x_i(0) = 0
      substeps: 10                          # RK4 at 10 kHz
      disturbance_amplitude: 5.0            # d(t) = 5 sin(0.5 t)
      disturbance_frequency: 0.5

  sensor:
    type: sensor
    realtime: {cpus: [1], pause_after_us: 20000}   # mode realtime: the chain on one CPU; pause after a stall

  observer:
    type: fuzzy_observer
    realtime: {cpus: [1], pause_after_us: 20000}   # mode realtime: the chain on one CPU; pause after a stall
    params:
      states: 2
      gains: [120.0, 3600.0]

  controller:
    type: ppc_controller
    realtime: {cpus: [1], pause_after_us: 20000}   # mode realtime: the chain on one CPU; pause after a stall
    params:
      design: relative_degree_2
      fault_compensation: true
      observer_gains: [120.0, 3600.0]
      c: [10.0, 20.0]
      kappa: [0.1]          # the paper's own; 0.02 (paper.yaml) diverges on one period of late torques
      k_psi: 0.05

  fault_injector:
    type: fault_injector  # applies the actuator faults below
    realtime: {cpus: [1], pause_after_us: 20000}   # mode realtime: the chain on one CPU; pause after a stall

  recorder:
    type: recorder

# The paper's intermittent actuator fault (section 5, eq. 6-7): u = eta u_m + u_k
# with eta = 0.8, u_k = 5 N m on [5, 10), [15, 20), [25, 30) s.
faults:
  paper:
    kind: actuator.effectiveness
    target: actuation
    schedule: {periodic: {period: 10.0, duty: 0.5, phase: 5.0}}
    params: {eta: 0.8, u_k: 5.0}
